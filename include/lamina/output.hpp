// Per-step HDF5 files and a temporal XDMF collection that ParaView opens.
#pragma once
#include <string>
#include <vector>

#include "lamina/particles.hpp"
#include "lamina/stokes.hpp"

namespace lamina {

// The output module's options: -output_dir, -output_every.
struct OutputOptions {
  char directory[PETSC_MAX_PATH_LEN] = "output";
  PetscInt every = 1;  // 0: none
  PetscBool overwrite = PETSC_FALSE;  // a fresh run may replace an earlier run's checkpoint
  PetscBool lockTakeover = PETSC_FALSE;  // take the directory's lock from a job on another host
  PetscReal lockStaleHours = 6;          // a lock of another host idle this long is taken over
  PetscErrorCode setFromOptions(MPI_Comm comm);
};

class Archive;

// A series file an observer keeps up to date (written at every output step, so that a stopped
// run keeps it).
struct SeriesFile {
  std::string name;    // file name in the output directory (with output on)
  std::string path;    // an explicit path instead (the observer's option), or empty
  std::string text;
  std::string option;  // the option that sets `path`
};
// Where a series file goes: its explicit path, else DIR/name when output is on, else nowhere ("").
std::string seriesPath(const SeriesFile &f, const std::string &directory, bool output);
// Rewrites each series file that has a place (atomically; rank 0's text).
PetscErrorCode writeSeriesFiles(MPI_Comm comm, const std::vector<SeriesFile> &series, const std::string &directory, bool output);
// Rank 0 creates and removes path (a probe before the first solve); one line naming the option
// when it cannot.
PetscErrorCode requireCreatable(MPI_Comm comm, const std::string &path, const std::string &option);

class OutputWriter {
public:
  PetscErrorCode setup(MPI_Comm comm, const std::string &directory, const std::string &scene);
  // Writes DIR/<scene>_<step>.h5 (mesh, the composite solution vector, particles if any) and
  // rewrites DIR/<scene>.xdmf to list every step so far.
  PetscErrorCode write(const Mesh &mesh, Vec solution, const Particles *particles, PetscInt step,
                       PetscReal time, PetscReal shortening);
  // The steps written so far, so that a restarted run's XDMF lists them too.
  PetscErrorCode archive(Archive &ar);
  PetscErrorCode view(PetscViewer viewer) const;
  // The run's id (written to DIR/.lamina.run and each step file).
  void setRunId(const std::string &id) { runId_ = id; }
  // The directory holds one run: takes its lock (a second concurrent run is refused, a lock
  // left by a dead process on this host is taken over), marks it with the run's id and removes
  // the files of an earlier run. A fresh run refuses a directory with a checkpoint unless
  // overwrite. A restart continues in its own directory (its id, or checkpointHome: the
  // directory its checkpoint was written to) keeping the steps its checkpoint lists, or in a
  // new one (listing no earlier step); another run's directory is refused before anything is
  // changed, unless overwrite. The XDMF is rewritten before the files it no longer lists are
  // removed. Call after archive() on a restart.
  // The lock: a lock of another host (whose process this host cannot see) is taken over when
  // it has been idle (no heartbeat) for options.lockStaleHours or with options.lockTakeover;
  // never one of a live process on this host.
  PetscErrorCode claim(const Mesh &mesh, bool restart, const OutputOptions &options, const std::string &checkpointHome);
  // Rank 0 marks the lock as alive (its modification time): called every step.
  void heartbeat() const;
  // Free space for about `bytes` per output step (twice that is required).
  PetscErrorCode requireSpace(double bytes) const;
  const std::string &directory() const { return directory_; }
  std::string xdmfPath() const;
  const std::vector<std::string> &files() const { return files_; }

  ~OutputWriter();

private:
  PetscErrorCode writeXdmf(const Mesh &mesh) const;
  PetscErrorCode createOutputGrid(const Mesh &mesh);

  // Velocity and coordinates go through a dof-2, non-periodic DMDA: a periodic mesh gets its
  // closing column (x = x1, a copy of x = x0) and a rotation dof is left out.
  DM grid_ = nullptr, scalarGrid_ = nullptr;  // scalar grid: the Cosserat rotation
  DM pressureGrid_ = nullptr;  // the pressure dofs alone, when the cells carry a multiplier too
  // A higher-order element (Q2-P1): the pressure sampled at the centres of each element's
  // order^dim sub-cells, the cells of the output grid (which holds every node).
  DM subcellGrid_ = nullptr;
  PetscErrorCode sampleSubcells(const Mesh &mesh, Vec cellDofs, Vec out) const;
  MPI_Comm comm_ = MPI_COMM_NULL;
  std::string directory_, scene_;
  std::vector<std::string> files_;  // h5 file names (relative to directory)
  std::vector<double> times_;
  std::vector<PetscInt> particleCounts_;  // per written step (0: no particles)
  bool hasDirector_ = false, hasStress_ = false;
  bool locked_ = false;  // rank 0 holds DIR/.lamina.lock
  std::string runId_;
};

} // namespace lamina

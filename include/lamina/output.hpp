// Per-step HDF5 files and a temporal XDMF collection that ParaView opens.
#pragma once
#include <set>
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
  std::string signature;  // the first bytes of every version of the file: what shows Lamina wrote one
};
// Where a series file goes: its explicit path, else DIR/name when output is on, else nowhere ("").
std::string seriesPath(const SeriesFile &f, const std::string &directory, bool output);
// Rewrites each series file that has a place (atomically; rank 0's text).
PetscErrorCode writeSeriesFiles(MPI_Comm comm, const std::vector<SeriesFile> &series, const std::string &directory, bool output);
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
  // Before anything is written: may this run write the directory? Read-only. The directory
  // holds one run; a second concurrent run is refused (a lock left by a dead process on this
  // host, or one of another host idle for options.lockStaleHours or with options.lockTakeover,
  // is taken over at commit; never one of a live process on this host). Every file Lamina
  // writes there is listed in DIR/.lamina.manifest; any other file refuses a fresh run (and a
  // restart in its own directory when it bears a name the run writes): Lamina never removes or
  // replaces a file it did not write, -overwrite included. A fresh run refuses a directory with
  // a checkpoint unless overwrite. A restart continues in its own directory (its id, or
  // checkpointHome: the directory its checkpoint was written to) keeping the steps its
  // checkpoint lists, or in a new one (listing no earlier step); another run's directory is
  // refused unless overwrite. `written`: the names the run writes there besides its steps and
  // XDMF (series, a summary inside). Call after archive() on a restart.
  PetscErrorCode inspect(bool restart, const OutputOptions &options, const std::string &checkpointHome, const std::vector<std::string> &written);
  // After every check that can refuse the run: creates the directory, takes the lock, marks it
  // with the run's id, lists `written` in the manifest and removes the earlier files inspect()
  // found (only files of the manifest; a restart's XDMF is rewritten first).
  PetscErrorCode commit(const Mesh &mesh, const std::vector<std::string> &written);
  // Lists names (relative to the directory) in the manifest before they are written.
  PetscErrorCode record(const std::vector<std::string> &names);
  // Rank 0 marks the lock as alive (its modification time): called every step.
  void heartbeat() const;
  // Free space for about `bytes` per output step (twice that is required, here and before
  // every step is written).
  PetscErrorCode requireSpace(double bytes);
  // Rank 0, when the run fails: removes the file being written (a step, the checkpoint) and
  // releases the lock.
  void abandon();
  void writingTo(const std::string &temporary) { writing_ = temporary; }
  const std::string &directory() const { return directory_; }
  std::string xdmfPath() const;
  const std::vector<std::string> &files() const { return files_; }

  ~OutputWriter();

private:
  PetscErrorCode writeXdmf(const Mesh &mesh);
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
  std::set<std::string> manifest_;  // rank 0: every name in DIR this run (or the run it continues) wrote
  struct Plan {  // what inspect() found and commit() does
    std::vector<std::string> stale;  // rank 0: earlier files to remove
    std::set<std::string> manifest;  // rank 0: the manifest kept (a restart in its own directory)
    bool staleLock = false, restart = false, own = true;
    std::string takenOver;
  } plan_;
  bool inspected_ = false;
  double stepBytes_ = 0;    // the estimate of one step's files
  std::string writing_;     // rank 0: the temporary step file being written
  std::string runId_;
};

} // namespace lamina

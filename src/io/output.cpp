#include "lamina/output.hpp"

#include <petscviewerhdf5.h>

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <ctime>
#include <utime.h>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>
#include <vector>

#include "lamina/archive.hpp"
#include "lamina/fault.hpp"
#include "lamina/log.hpp"
#include "lamina/options.hpp"
#include "lamina/ownership.hpp"
#include "lamina/summary.hpp"

namespace lamina {

PetscErrorCode OutputOptions::setFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscOptionsBegin(comm, NULL, "Output options", NULL);
  PetscCall(LaminaOptionsString("-output_dir", "Directory for HDF5 + XDMF output", NULL, directory, directory, sizeof directory, NULL));
  PetscCall(LaminaOptionsInt("-output_every", "Write output every N steps (0: none)", NULL, every, &every, NULL));
  PetscCall(LaminaOptionsBool("-overwrite", "Start a fresh run in a directory that holds an earlier Lamina run's checkpoint (files Lamina did not write are never replaced)", NULL, overwrite, &overwrite, NULL));
  PetscCall(LaminaOptionsBool("-output_lock_takeover", "Take the output directory's lock from a job on another host (that job must have ended)", NULL, lockTakeover,
                              &lockTakeover, NULL));
  PetscCall(LaminaOptionsReal("-output_lock_stale", "Hours after which an idle lock of another host is taken over", NULL, lockStaleHours, &lockStaleHours, NULL));
  PetscOptionsEnd();
  PetscCall(requireAtLeast(comm, "-output_every", every, 0));
  PetscCall(requirePositive(comm, "-output_lock_stale", lockStaleHours));
  PetscFunctionReturn(0);
}

std::string seriesPath(const SeriesFile &f, const std::string &directory, bool output) {
  if (!f.path.empty()) return f.path;
  return output ? directory + "/" + f.name : std::string();
}

PetscErrorCode writeSeriesFiles(MPI_Comm comm, const std::vector<SeriesFile> &series, const std::string &directory, bool output) {
  PetscFunctionBeginUser;
  for (const SeriesFile &f : series) {
    const std::string path = seriesPath(f, directory, output);
    if (!path.empty()) PetscCall(writeFileAtomically(comm, path, f.text));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriter::archive(Archive &ar) {
  PetscFunctionBeginUser;
  PetscInt n = (PetscInt)files_.size();
  PetscCall(ar.count("output/steps", &n, 100000000));
  PetscCall(ar.reals("output/times", &times_, true));  // its length is checked against the file: n must agree before it sizes anything
  PetscCheck((size_t)n == times_.size(), comm_, kInputError, "checkpoint: output/steps (%" PetscInt_FMT ") and output/times (%zu) disagree", n, times_.size());
  if (ar.reading()) files_.assign(n, std::string());
  for (PetscInt s = 0; s < n; ++s) {
    PetscCall(ar.text("output/file/" + std::to_string(s), &files_[s]));
    // Only names this writer gives (they go into the XDMF unescaped): <scene>_NNNNN.h5
    const std::string &f = files_[s];
    const bool ours = f.size() == scene_.size() + 9 && f.compare(0, scene_.size() + 1, scene_ + "_") == 0 &&
                      std::all_of(f.begin() + scene_.size() + 1, f.end() - 3, ::isdigit) && f.compare(f.size() - 3, 3, ".h5") == 0;
    PetscCheck(!ar.reading() || ours, comm_, kInputError, "checkpoint: output/file/%" PetscInt_FMT " is '%s', not a step file name of scene %s", s, f.c_str(), scene_.c_str());
  }
  std::vector<long> counts(particleCounts_.begin(), particleCounts_.end());
  PetscCall(ar.integers("output/particle_counts", &counts));
  particleCounts_.assign(counts.begin(), counts.end());
  PetscCheck(times_.size() == files_.size() && counts.size() == files_.size() && std::is_sorted(times_.begin(), times_.end()), comm_, kInputError,
             "checkpoint: output/times, output/particle_counts and output/steps disagree or the times decrease");
  PetscCall(ar.flag("output/has_director", &hasDirector_));
  PetscCall(ar.flag("output/has_stress", &hasStress_));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriter::view(PetscViewer viewer) const {
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "output: %s (%zu steps written)\n", xdmfPath().c_str(), files_.size()));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriter::setup(MPI_Comm comm, const std::string &directory, const std::string &scene) {
  PetscFunctionBeginUser;
  comm_ = comm;
  directory_ = directory.empty() ? "." : directory;
  scene_ = scene;  // the directory is made at commit()
  PetscFunctionReturn(0);
}

namespace {
const char kLock[] = ".lamina.lock", kIdentity[] = ".lamina.run", kManifest[] = ".lamina.manifest", kManifestHeader[] = "# files Lamina wrote here";

std::string hostName() {
  char host[256] = "";
  gethostname(host, sizeof host - 1);
  return host;
}
} // namespace

namespace {
bool sameDirectory(const std::string &a, const std::string &b) {
  struct stat sa, sb;
  return !a.empty() && !b.empty() && stat(a.c_str(), &sa) == 0 && stat(b.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}
} // namespace

void OutputWriter::heartbeat() const {
  if (locked_) utime((directory_ + "/" + kLock).c_str(), nullptr);
}

namespace {

bool endsWith(const std::string &s, const std::string &tail) { return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0; }

std::set<std::string> readManifest(const std::string &path) {
  std::set<std::string> names;
  if (pathKind(path) != PathKind::Regular) return names;
  std::ifstream in(path);
  std::string line;
  if (!std::getline(in, line) || line != kManifestHeader) return names;
  while (std::getline(in, line))
    if (!line.empty()) names.insert(line);
  return names;
}

// A name the manifest covers: listed, or the temporary file of one listed ("X.tmp", "X.tmpN").
bool covered(const std::set<std::string> &manifest, const std::string &name) {
  if (manifest.count(name)) return true;
  const size_t t = name.rfind(".tmp");
  return t != std::string::npos && t > 0 && manifest.count(name.substr(0, t)) && name.find_first_not_of("0123456789", t + 4) == std::string::npos;
}
} // namespace

PetscErrorCode OutputWriter::record(const std::vector<std::string> &names) {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  int added = 0;  // rank 0 keeps the manifest
  if (rank == 0)
    for (const std::string &n : names) added = manifest_.insert(n).second || added;
  PetscCallMPI(MPI_Bcast(&added, 1, MPI_INT, 0, comm_));
  if (!added) PetscFunctionReturn(0);
  std::string text = std::string(kManifestHeader) + "\n";
  for (const std::string &n : manifest_) text += n + "\n";
  PetscCall(writeFileAtomically(comm_, directory_ + "/" + kManifest, text));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriter::inspect(bool restart, const OutputOptions &options, const std::string &checkpointHome, const std::vector<std::string> &written) {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  const std::string lock = directory_ + "/" + kLock;
  // 0: ok, 1: not writable, 2: in use on this host, 3: a checkpoint of another run, 4: a restart into another run's directory, 5: locked from another host,
  // 6: not a directory, 7: a file Lamina did not write, 8: the lock is not a regular file
  int status = 0, own = 1;
  char holder[1024] = "", takenOver[512] = "";
  plan_ = Plan();
  if (rank == 0) {
    const PathKind kind = pathKind(directory_);
    if (kind == PathKind::Missing) {  // created at commit: its nearest existing parent must be a writable directory
      std::string up = canonicalPath(directory_);
      while (pathKind(up) == PathKind::Missing && up.size() > 1) up = up.substr(0, std::max<size_t>(1, up.rfind('/')));
      if (pathKind(up) != PathKind::Directory) status = 6, std::snprintf(holder, sizeof holder, "%s", up.c_str());
      else if (access(up.c_str(), W_OK | X_OK) != 0) status = 1;
    } else if (kind != PathKind::Directory) {
      status = 6, std::snprintf(holder, sizeof holder, "%s", directory_.c_str());
    } else if (access(directory_.c_str(), W_OK | X_OK) != 0) {
      status = 1;
    }
    const PathKind lockKind = status == 0 ? pathKind(lock) : PathKind::Missing;
    if (lockKind != PathKind::Missing && lockKind != PathKind::Regular) status = 8;
    if (status == 0 && lockKind == PathKind::Regular) {
      std::ifstream in(lock);
      std::string host;
      long pid = 0;
      in >> host >> pid;
      struct stat st;
      const double idleHours = stat(lock.c_str(), &st) == 0 ? std::difftime(std::time(nullptr), st.st_mtime) / 3600 : 0;
      const bool here = host == hostName(), deadHere = here && pid > 0 && kill((pid_t)pid, 0) != 0 && errno == ESRCH;
      if (deadHere || (!here && (options.lockTakeover || idleHours > options.lockStaleHours))) {
        if (!deadHere)
          std::snprintf(takenOver, sizeof takenOver, "host %s, pid %ld, idle %.2g h%s", host.c_str(), pid, idleHours, options.lockTakeover ? ", -output_lock_takeover" : "");
        plan_.staleLock = true;  // left by a process that no longer exists (or by one on another host the user says has ended)
      } else {
        std::snprintf(holder, sizeof holder, "host %s, pid %ld, last active %.2g h ago", host.c_str(), pid, idleHours);
        status = here ? 2 : 5;
      }
    }
    std::string owner;
    if (pathKind(directory_ + "/" + kIdentity) == PathKind::Regular) std::ifstream(directory_ + "/" + kIdentity) >> owner;
    const std::set<std::string> manifest = readManifest(directory_ + "/" + kManifest);
    const bool readsHere = restart && sameDirectory(directory_, checkpointHome);
    std::vector<std::string> owned, foreign;  // relative names
    std::function<void(const std::string &)> scan = [&](const std::string &sub) {
      DIR *d = opendir((directory_ + sub).c_str());
      if (!d) return;
      while (dirent *e = readdir(d)) {
        const std::string leaf = e->d_name, name = sub.empty() ? leaf : sub.substr(1) + "/" + leaf;
        if (leaf == "." || leaf == "..") continue;
        if (sub.empty() && (leaf == kLock || leaf == kManifest || leaf == kIdentity || (leaf.rfind(kManifest, 0) == 0 && covered({kManifest}, leaf)) ||
                            (leaf.rfind(kIdentity, 0) == 0 && covered({kIdentity}, leaf))))
          continue;
        // The checkpoint this restart reads counts as the run's, wherever it was copied.
        const bool read = readsHere && (name == "checkpoint" || name == "checkpoint/checkpoint.h5");
        if ((manifest.count(name + "/") || read) && pathKind(directory_ + "/" + name) == PathKind::Directory) scan("/" + name);
        else if ((covered(manifest, name) || read) && pathKind(directory_ + "/" + name) == PathKind::Regular) owned.push_back(name);
        else foreign.push_back(name);
      }
      closedir(d);
    };
    if (status == 0 && kind == PathKind::Directory) scan("");
    std::sort(owned.begin(), owned.end());
    std::sort(foreign.begin(), foreign.end());
    const std::string checkpoint = "checkpoint/checkpoint.h5";
    const bool hasCheckpoint = std::find(owned.begin(), owned.end(), checkpoint) != owned.end();
    // A name this run writes (its steps, XDMF, series, checkpoint): a foreign file there would be replaced.
    auto collides = [&](const std::string &f) {
      return f.rfind("checkpoint", 0) == 0 || f.rfind(scene_ + "_", 0) == 0 || f.rfind(scene_ + ".xdmf", 0) == 0 ||
             std::any_of(written.begin(), written.end(), [&](const std::string &w) { return f.rfind(w, 0) == 0; });
    };
    if (status == 0 && restart) {
      // Its own directory: the one its id names, or (a run older than ids) the one whose
      // checkpoint it is; else only a new directory, one with no run's files in it. In its
      // own directory the files of others are left alone unless they bear a name it writes.
      own = owner == runId_ || (owner.empty() && readsHere);
      auto clash = own ? std::find_if(foreign.begin(), foreign.end(), collides) : foreign.begin();
      if (clash != foreign.end()) {
        status = 7, std::snprintf(holder, sizeof holder, "%s", clash->c_str());
      } else if (!own && (!owner.empty() || !owned.empty()) && !options.overwrite) {
        status = 4, std::snprintf(holder, sizeof holder, "%s", owner.empty() ? "unnamed" : owner.c_str());
      }
    } else if (status == 0 && !foreign.empty()) {
      status = 7, std::snprintf(holder, sizeof holder, "%s", foreign.front().c_str());
    } else if (status == 0 && !options.overwrite && hasCheckpoint) {
      status = 3;
    }
    if (status == 0) {
      std::vector<std::string> keep;
      if (restart && own) {
        keep = files_;
        keep.push_back(scene_ + ".xdmf");
        keep.insert(keep.end(), written.begin(), written.end());  // series and summaries are rewritten from the checkpoint's
        plan_.manifest = manifest;
      }
      if (readsHere) keep.push_back(checkpoint);  // never the checkpoint this restart reads
      for (const std::string &f : owned)
        if (std::find(keep.begin(), keep.end(), f) == keep.end()) plan_.stale.push_back(f);
      // A fresh run's XDMF goes first (nothing then names a removed file); a restart's is rewritten.
      std::stable_partition(plan_.stale.begin(), plan_.stale.end(), [](const std::string &f) { return endsWith(f, ".xdmf"); });
    }
  }
  PetscCallMPI(MPI_Bcast(&status, 1, MPI_INT, 0, comm_));
  PetscCallMPI(MPI_Bcast(&own, 1, MPI_INT, 0, comm_));
  PetscCallMPI(MPI_Bcast(holder, sizeof holder, MPI_CHAR, 0, comm_));
  PetscCallMPI(MPI_Bcast(takenOver, sizeof takenOver, MPI_CHAR, 0, comm_));
  PetscCheck(status != 1, comm_, kInputError, "option -output_dir: cannot write to '%s'", directory_.c_str());
  PetscCheck(status != 6, comm_, kInputError, "option -output_dir: '%s' is not a directory", holder);
  PetscCheck(status != 8, comm_, kInputError, "option -output_dir: '%s/%s' is not a regular file (Lamina's lock); remove it", directory_.c_str(), kLock);
  PetscCheck(status != 2, comm_, kInputError, "option -output_dir: '%s' is in use by a running process on this host (%s)", directory_.c_str(), holder);
  PetscCheck(status != 5, comm_, kInputError,
             "option -output_dir: '%s' is locked by a job on another host (%s); if that job has ended, add -output_lock_takeover (a lock idle for over %g h is taken over)",
             directory_.c_str(), holder, (double)options.lockStaleHours);
  PetscCheck(status != 7, comm_, kInputError,
             "option -output_dir: '%s' holds '%s', which Lamina did not write; name a new or empty directory (Lamina replaces only its own files, -overwrite included)",
             directory_.c_str(), holder);
  PetscCheck(status != 3, comm_, kInputError,
             "option -output_dir: '%s' holds the checkpoint of an earlier run; continue it with -restart %s/checkpoint, or -overwrite",
             directory_.c_str(), directory_.c_str());
  PetscCheck(status != 4, comm_, kInputError,
             "option -output_dir: '%s' holds another run's files (run %s); a restart continues in its own directory or in a new, empty one (-overwrite replaces that run's files)",
             directory_.c_str(), holder);
  plan_.takenOver = takenOver;
  plan_.restart = restart;
  plan_.own = own;
  inspected_ = true;
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriter::commit(const Mesh &mesh, const std::vector<std::string> &written) {
  PetscFunctionBeginUser;
  PetscCheck(inspected_, comm_, PETSC_ERR_ORDER, "OutputWriter::commit before inspect");
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  PetscCall(makeDirectories(comm_, directory_, "-output_dir"));
  const std::string lock = directory_ + "/" + kLock;
  int status = 0;
  if (rank == 0) {
    if (plan_.staleLock) std::remove(lock.c_str());
    const int fd = open(lock.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
    if (fd >= 0) {
      const std::string me = hostName() + " " + std::to_string((long)getpid()) + " " + std::to_string((long)std::time(nullptr)) + "\n";
      status = ::write(fd, me.c_str(), me.size()) == (ssize_t)me.size() ? 0 : 1;
      close(fd);
      locked_ = status == 0;
    } else {
      status = errno == EEXIST ? 2 : 1;  // another run took it since the inspection
    }
  }
  PetscCallMPI(MPI_Bcast(&status, 1, MPI_INT, 0, comm_));
  PetscCheck(status != 1, comm_, PETSC_ERR_FILE_WRITE, "option -output_dir: cannot write to '%s'", directory_.c_str());
  PetscCheck(status != 2, comm_, kInputError, "option -output_dir: '%s' was taken by another run while this one started", directory_.c_str());
  if (!plan_.takenOver.empty()) PetscCall(PetscPrintf(comm_, "lamina: note: took over the lock of '%s' (%s)\n", directory_.c_str(), plan_.takenOver.c_str()));
  if (plan_.restart && !plan_.own) files_.clear(), times_.clear(), particleCounts_.clear();  // the earlier steps are not in this directory
  PetscCall(writeFileAtomically(comm_, directory_ + "/" + kIdentity, runId_ + "\n"));
  manifest_ = plan_.manifest;  // a restart in its own directory keeps what its run wrote
  manifest_.insert(plan_.stale.begin(), plan_.stale.end());
  PetscCall(record(written));
  if (plan_.restart) PetscCall(writeXdmf(mesh));  // the steps kept, before any file it no longer lists goes
  if (rank == 0)
    for (const std::string &f : plan_.stale) std::remove((directory_ + "/" + f).c_str());
  for (const std::string &f : plan_.stale)
    if (!std::count(written.begin(), written.end(), f)) manifest_.erase(f);
  {  // rewritten without the removed names
    std::string text = std::string(kManifestHeader) + "\n";
    for (const std::string &n : manifest_) text += n + "\n";
    PetscCall(writeFileAtomically(comm_, directory_ + "/" + kManifest, text));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriter::requireSpace(double bytes) {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  double available = 1e300;
  struct statvfs fs;
  std::string where = directory_;  // (not made yet at the preflight: its nearest existing parent)
  while (rank == 0 && pathKind(where) == PathKind::Missing && where.find('/') != std::string::npos) where = where.substr(0, where.rfind('/'));
  if (rank == 0 && pathKind(where) == PathKind::Missing) where = ".";
  if (rank == 0 && statvfs(where.c_str(), &fs) == 0) available = (double)fs.f_bavail * (double)fs.f_frsize;
  PetscCallMPI(MPI_Bcast(&available, 1, MPI_DOUBLE, 0, comm_));
  PetscCheck(available >= 2 * bytes, comm_, PETSC_ERR_USER_INPUT,
             "option -output_dir: '%s' has %.3g MB free, one output step needs about %.3g MB", directory_.c_str(), available / 1e6, bytes / 1e6);
  stepBytes_ = bytes;
  PetscFunctionReturn(0);
}

void OutputWriter::abandon() {
  int rank = 0;
  if (comm_ != MPI_COMM_NULL) MPI_Comm_rank(comm_, &rank);
  if (rank != 0) return;
  if (!writing_.empty()) std::remove(writing_.c_str());  // the step being written when the run failed
  writing_.clear();
  if (locked_) std::remove((directory_ + "/" + kLock).c_str());
  locked_ = false;
}

OutputWriter::~OutputWriter() {
  if (locked_) std::remove((directory_ + "/" + kLock).c_str());
  DMDestroy(&grid_);
  DMDestroy(&scalarGrid_);
  DMDestroy(&pressureGrid_);
  DMDestroy(&subcellGrid_);
}

// The element's pressure (its order^dim sub-cells' centres through the pressure basis), x fastest
// over the rank's block of the sub-cell grid.
PetscErrorCode OutputWriter::sampleSubcells(const Mesh &mesh, Vec cellDofs, Vec out) const {
  PetscFunctionBeginUser;
  const int dim = mesh.dim();
  const PetscInt p = mesh.order(), nc = mesh.cellDofs();
  const PetscInt block[3] = {p * (mesh.ex1() - mesh.ex0()), p * (mesh.ey1() - mesh.ey0()), dim == 3 ? p * (mesh.ez1() - mesh.ez0()) : 1};
  const PetscScalar *c;
  PetscScalar *o;
  PetscCall(VecGetArrayRead(cellDofs, &c));
  PetscCall(VecGetArray(out, &o));
  const PetscInt e0[3] = {mesh.ex0(), mesh.ey0(), mesh.ez0()};
  mesh.forOwnedElements([&](const PetscInt e[3]) {
    const PetscInt cell = mesh.cellLocalIndex(e[0], e[1], e[2]), subs = dim == 2 ? p * p : p * p * p;
    for (PetscInt s = 0; s < subs; ++s) {
      const PetscInt sub[3] = {s % p, (s / p) % p, s / (p * p)};
      double xi[3], Np[4];
      for (int d = 0; d < dim; ++d) xi[d] = -1 + (2 * sub[d] + 1.0) / p;
      if (dim == 2) mesh.elementType<2>().pressureBasis(xi, Np);
      else mesh.elementType<3>().pressureBasis(xi, Np);
      double value = 0;
      for (PetscInt k = 0; k < mesh.layout().pressureDofs; ++k) value += Np[k] * PetscRealPart(c[cell * nc + k]);
      PetscInt g[3] = {0, 0, 0};
      for (int d = 0; d < dim; ++d) g[d] = p * (e[d] - e0[d]) + sub[d];
      o[g[0] + block[0] * (g[1] + block[1] * g[2])] = value;
    }
  });
  PetscCall(VecRestoreArrayRead(cellDofs, &c));
  PetscCall(VecRestoreArray(out, &o));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriter::createOutputGrid(const Mesh &mesh) {
  PetscFunctionBeginUser;
  if (mesh.dim() == 3) {  // the nodal grid with 3 components per node (coordinates, velocity)
    PetscInt r[3];
    const PetscInt *l[3];
    PetscCall(DMDAGetInfo(mesh.nodal(), NULL, NULL, NULL, NULL, &r[0], &r[1], &r[2], NULL, NULL, NULL, NULL, NULL, NULL));
    PetscCall(DMDAGetOwnershipRanges(mesh.nodal(), &l[0], &l[1], &l[2]));
    PetscCall(DMDACreate3d(comm_, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, mesh.nodes(0), mesh.nodes(1), mesh.nodes(2), r[0], r[1],
                           r[2], 3, 0, l[0], l[1], l[2], &grid_));
    PetscCall(DMSetUp(grid_));
  } else {
    PetscInt rx, ry;
    const PetscInt *lx, *ly;
    PetscCall(DMDAGetInfo(mesh.nodal(), NULL, NULL, NULL, NULL, &rx, &ry, NULL, NULL, NULL, NULL, NULL, NULL, NULL));
    PetscCall(DMDAGetOwnershipRanges(mesh.nodal(), &lx, &ly, NULL));
    std::vector<PetscInt> ox(lx, lx + rx), oy(ly, ly + ry);
    const PetscInt extra = mesh.periodicX() ? 1 : 0;
    ox.back() += extra;
    PetscCall(DMDACreate2d(comm_, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, mesh.nodesX() + extra, mesh.nodesY(), rx, ry, 2, 0, ox.data(), oy.data(),
                           &grid_));
    PetscCall(DMSetUp(grid_));
    if (mesh.layout().multiplier) {
      const PetscInt *cx, *cy;
      PetscCall(DMDAGetOwnershipRanges(mesh.cells(), &cx, &cy, NULL));
      PetscCall(DMDACreate2d(comm_, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, mesh.mx(), mesh.my(), rx, ry, mesh.element().pressureDofsPerElement(), 0, cx,
                             cy, &pressureGrid_));
      PetscCall(DMSetUp(pressureGrid_));
    }
    if (mesh.layout().rotation) {
      PetscCall(DMDACreate2d(comm_, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, mesh.nodesX() + extra, mesh.nodesY(), rx, ry, 1, 0, ox.data(), oy.data(),
                             &scalarGrid_));
      PetscCall(DMSetUp(scalarGrid_));
    }
  }
  if (mesh.order() > 1) {  // the sub-cell grid: order x the cells' ownership along each axis
    const PetscInt p = mesh.order();
    PetscInt r[3];
    const PetscInt *l[3] = {NULL, NULL, NULL};
    PetscCall(DMDAGetInfo(mesh.cells(), NULL, NULL, NULL, NULL, &r[0], &r[1], &r[2], NULL, NULL, NULL, NULL, NULL, NULL));
    PetscCall(DMDAGetOwnershipRanges(mesh.cells(), &l[0], &l[1], mesh.dim() == 3 ? &l[2] : NULL));
    std::vector<PetscInt> o[3];
    for (int d = 0; d < mesh.dim(); ++d)
      for (PetscInt k = 0; k < r[d]; ++k) o[d].push_back(p * l[d][k]);
    if (mesh.dim() == 2)
      PetscCall(DMDACreate2d(comm_, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, p * mesh.mx(), p * mesh.my(), r[0], r[1], 1, 0, o[0].data(), o[1].data(),
                             &subcellGrid_));
    else
      PetscCall(DMDACreate3d(comm_, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DM_BOUNDARY_NONE, DMDA_STENCIL_BOX, p * mesh.mx(), p * mesh.my(), p * mesh.mz(), r[0], r[1],
                             r[2], 1, 0, o[0].data(), o[1].data(), o[2].data(), &subcellGrid_));
    PetscCall(DMSetUp(subcellGrid_));
  }
  PetscFunctionReturn(0);
}

std::string OutputWriter::xdmfPath() const { return directory_ + "/" + scene_ + ".xdmf"; }

static PetscErrorCode viewNamed(PetscViewer viewer, Vec v, const char *name) {
  PetscFunctionBeginUser;
  PetscCall(PetscObjectSetName((PetscObject)v, name));
  PetscCall(VecView(v, viewer));
  PetscFunctionReturn(0);
}

// A particle field as a plain MPI Vec of block size bs: HDF5 dataset [N][bs] ([N] for bs 1).
template <typename T>
static PetscErrorCode viewParticleField(PetscViewer viewer, const Particles &particles, const char *field,
                                        PetscInt bs, const char *name) {
  PetscFunctionBeginUser;
  const PetscInt n = particles.localCount();
  Vec v;
  PetscCall(VecCreateMPI(particles.mesh().comm(), n * bs, PETSC_DETERMINE, &v));
  PetscCall(VecSetBlockSize(v, bs));
  T *data;
  PetscScalar *a;
  PetscCall(particles.get(field, &data));
  PetscCall(VecGetArray(v, &a));
  for (PetscInt k = 0; k < n * bs; ++k) a[k] = (PetscScalar)data[k];
  PetscCall(VecRestoreArray(v, &a));
  PetscCall(particles.restore(field, &data));
  PetscCall(viewNamed(viewer, v, name));
  PetscCall(VecDestroy(&v));
  PetscFunctionReturn(0);
}

// 0 ... N-1: the Polyvertex connectivity. Without it ParaView's Xdmf3 readers load the particle
// points but make no cells of them (nothing renders).
static PetscErrorCode viewParticleIndex(PetscViewer viewer, const Particles &particles) {
  PetscFunctionBeginUser;
  Vec v;
  PetscInt start, end;
  PetscCall(VecCreateMPI(particles.mesh().comm(), particles.localCount(), PETSC_DETERMINE, &v));
  PetscCall(VecGetOwnershipRange(v, &start, &end));
  PetscScalar *a;
  PetscCall(VecGetArray(v, &a));
  for (PetscInt k = start; k < end; ++k) a[k - start] = (PetscScalar)k;
  PetscCall(VecRestoreArray(v, &a));
  PetscCall(viewNamed(viewer, v, "index"));
  PetscCall(VecDestroy(&v));
  PetscFunctionReturn(0);
}

PetscErrorCode OutputWriter::write(const Mesh &mesh, Vec solution, const Particles *particles, PetscInt step,
                                   PetscReal time, PetscReal shortening) {
  PetscMPIInt rank;
  PetscFunctionBeginUser;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  char name[PETSC_MAX_PATH_LEN];
  PetscCall(PetscSNPrintf(name, sizeof name, "%s_%05" PetscInt_FMT ".h5", scene_.c_str(), step));
  const std::string path = directory_ + "/" + name, tmp = path + ".tmp";
  PetscCall(record({name}));  // listed before it exists: a crash leaves no file the manifest misses
  {  // a disk that fills stops every rank here, before HDF5 fails on the rank that writes metadata alone
    double available = 1e300;
    struct statvfs fs;
    if (rank == 0 && statvfs(directory_.c_str(), &fs) == 0) available = (double)fs.f_bavail * (double)fs.f_frsize;
    PetscCallMPI(MPI_Bcast(&available, 1, MPI_DOUBLE, 0, comm_));
    PetscCheck(available >= 2 * stepBytes_, comm_, PETSC_ERR_FILE_WRITE, "'%s' has %.3g MB free, a step needs about %.3g MB", directory_.c_str(), available / 1e6,
               stepBytes_ / 1e6);
  }
  writing_ = tmp;

  // Written under a temporary name and renamed when closed: a crash leaves no complete-looking file.
  PetscCall(PetscLogEventBegin(logEvents().output, 0, 0, 0, 0));
  PetscViewer viewer;
  PetscCall(PetscViewerHDF5Open(comm_, tmp.c_str(), FILE_MODE_WRITE, &viewer));
  PetscCall(faultPoint(comm_, "output"));  // an error from here on leaves the viewer open: closing it is collective
  if (!grid_) PetscCall(createOutputGrid(mesh));
  Vec u, p, uLocal, coords, velocity;
  PetscCall(DMCompositeGetAccess(mesh.pack(), solution, &u, &p));
  PetscCall(DMGetLocalVector(mesh.nodal(), &uLocal));
  PetscCall(DMGlobalToLocal(mesh.nodal(), u, INSERT_VALUES, uLocal));
  PetscCall(DMCreateGlobalVector(grid_, &coords));
  PetscCall(DMCreateGlobalVector(grid_, &velocity));
  Vec rotation = nullptr;
  if (scalarGrid_) PetscCall(DMCreateGlobalVector(scalarGrid_, &rotation));
  {
    const PetscScalar *ul;
    PetscScalar *c, *v;
    PetscInt xs, ys, zs, nx, ny, nz;
    PetscCall(DMDAGetCorners(grid_, &xs, &ys, &zs, &nx, &ny, &nz));
    const int dim = mesh.dim();
    PetscCall(VecGetArrayRead(uLocal, &ul));
    PetscCall(VecGetArray(coords, &c));
    PetscCall(VecGetArray(velocity, &v));
    PetscScalar *r = nullptr;
    if (rotation) PetscCall(VecGetArray(rotation, &r));
    const PetscInt dofs = mesh.nodalDofs();
    for (PetscInt l = zs, k = 0; l < zs + nz; ++l)
      for (PetscInt j = ys; j < ys + ny; ++j)
        for (PetscInt i = xs; i < xs + nx; ++i, ++k) {
          const PetscInt n = mesh.localNodeIndex(i, j, dim == 3 ? l : 0);
          for (PetscInt d = 0; d < dim; ++d) {
            c[dim * k + d] = mesh.nodeCoordinates(n)[d];
            v[dim * k + d] = ul[dofs * n + d];
          }
          if (r) r[k] = ul[dofs * n + mesh.layout().rotationComponent()];
        }
    if (r) PetscCall(VecRestoreArray(rotation, &r));
    PetscCall(VecRestoreArrayRead(uLocal, &ul));
    PetscCall(VecRestoreArray(coords, &c));
    PetscCall(VecRestoreArray(velocity, &v));
  }
  PetscCall(DMRestoreLocalVector(mesh.nodal(), &uLocal));
  PetscCall(PetscViewerHDF5PushGroup(viewer, "/mesh"));
  PetscCall(viewNamed(viewer, coords, "coordinates"));
  PetscCall(PetscViewerHDF5PopGroup(viewer));
  PetscCall(PetscViewerHDF5PushGroup(viewer, "/fields"));
  PetscCall(viewNamed(viewer, velocity, "velocity"));
  if (rotation) PetscCall(viewNamed(viewer, rotation, "rotation"));
  if (subcellGrid_) {  // a higher-order pressure, sampled on the output grid's cells
    Vec sampled;
    PetscCall(DMCreateGlobalVector(subcellGrid_, &sampled));
    PetscCall(sampleSubcells(mesh, p, sampled));
    PetscCall(viewNamed(viewer, sampled, "pressure"));
    PetscCall(VecDestroy(&sampled));
  } else if (pressureGrid_) {  // leave the multiplier out: one P0 pressure per element
    Vec pOnly;
    PetscCall(DMCreateGlobalVector(pressureGrid_, &pOnly));
    PetscCall(VecStrideGather(p, 0, pOnly, INSERT_VALUES));
    PetscCall(viewNamed(viewer, pOnly, "pressure"));
    PetscCall(VecDestroy(&pOnly));
  } else {
    PetscCall(viewNamed(viewer, p, "pressure"));
  }
  PetscCall(DMCompositeRestoreAccess(mesh.pack(), solution, &u, &p));
  PetscCall(PetscViewerHDF5PopGroup(viewer));
  PetscCall(VecDestroy(&coords));
  PetscCall(VecDestroy(&velocity));
  PetscCall(VecDestroy(&rotation));
  PetscInt nParticles = 0;
  if (particles) {
    PetscCall(particles->globalCount(&nParticles));
    PetscCall(PetscViewerHDF5PushGroup(viewer, "/particles"));
    PetscCall(viewParticleField<double>(viewer, *particles, Particles::kPosition, mesh.dim(), "position"));
    PetscCall(viewParticleField<PetscInt>(viewer, *particles, Particles::kMaterial, 1, "material"));
    PetscCall(viewParticleIndex(viewer, *particles));
    if (particles->hasField(Particles::kDirector))
      PetscCall(viewParticleField<double>(viewer, *particles, Particles::kDirector, mesh.dim(), "director"));
    if (particles->hasField(Particles::kStress))
      PetscCall(viewParticleField<double>(viewer, *particles, Particles::kStress, mesh.dim() == 3 ? 6 : 3, "stress"));
    PetscCall(PetscViewerHDF5PopGroup(viewer));
  }

  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "time", PETSC_REAL, &time));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "step", PETSC_INT, &step));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "shortening", PETSC_REAL, &shortening));
  PetscCall(PetscViewerHDF5WriteAttribute(viewer, "/", "run_id", PETSC_STRING, runId_.c_str()));
  PetscCall(PetscViewerDestroy(&viewer));
  int ok = 1;
  if (rank == 0) ok = std::rename(tmp.c_str(), path.c_str()) == 0;
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm_));
  PetscCheck(ok, comm_, PETSC_ERR_FILE_WRITE, "cannot rename %s", tmp.c_str());

  writing_.clear();
  files_.push_back(name);
  times_.push_back(time);
  particleCounts_.push_back(nParticles);
  hasDirector_ = particles && particles->hasField(Particles::kDirector);
  hasStress_ = particles && particles->hasField(Particles::kStress);
  PetscCall(writeXdmf(mesh));
  PetscCall(PetscLogEventEnd(logEvents().output, 0, 0, 0, 0));
  PetscFunctionReturn(0);
}

// A temporal collection with one uniform 2DSMesh (3-D: 3DSMesh, hexahedra) grid per step.
// ParaView 5.11 reads 2DSMesh with XY geometry; 2DCoRectMesh lands in the Y-Z plane (see
// doc/design.md).
PetscErrorCode OutputWriter::writeXdmf(const Mesh &mesh) {
  PetscFunctionBeginUser;
  PetscCall(record({scene_ + ".xdmf"}));
  const PetscInt p = mesh.order();
  const bool three = mesh.dim() == 3;
  const long nx = p * mesh.mx() + 1, ny = mesh.nodesY(), mx = mesh.mx(), my = mesh.my();  // periodic: closing column added
  auto item = [](const std::string &dims, const std::string &file, const char *dataset) {
    return "<DataItem Dimensions=\"" + dims + "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">" +
           file + ":" + dataset + "</DataItem>";
  };
  // The grid holds every node; a higher-order element's cells are its order^dim sub-cells.
  const std::string depth = three ? std::to_string((long)mesh.nodes(2)) + " " : std::string(), cellDepth = three ? std::to_string((long)(p * mesh.mz())) + " " : std::string();
  const std::string node = depth + std::to_string(ny) + " " + std::to_string(nx);
  const std::string cell = cellDepth + std::to_string(p * my) + " " + std::to_string(p * mx);
  const std::string components = three ? " 3" : " 2";
  std::ostringstream os;
  os << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n<Xdmf Version=\"2.0\">\n"
     << " <Domain>\n  <Grid Name=\"" << scene_ << "\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (size_t s = 0; s < files_.size(); ++s) {
    const std::string &f = files_[s];
    // One spatial collection per step: the mesh and, with particles, a Polyvertex grid.
    os << "   <Grid Name=\"step\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
       << "    <Time Value=\"" << jsonNumber(times_[s]) << "\"/>\n"
       << "   <Grid Name=\"mesh\" GridType=\"Uniform\">\n"
       << "    <Topology TopologyType=\"" << (three ? "3DSMesh" : "2DSMesh") << "\" Dimensions=\"" << node << "\"/>\n"
       << "    <Geometry GeometryType=\"" << (three ? "XYZ" : "XY") << "\">" << item(node + components, f, "/mesh/coordinates") << "</Geometry>\n"
       << "    <Attribute Name=\"velocity\" AttributeType=\"Vector\" Center=\"Node\">"
       << item(node + components, f, "/fields/velocity") << "</Attribute>\n"
       << "    <Attribute Name=\"pressure\" AttributeType=\"Scalar\" Center=\"Cell\">"
       << item(cell, f, "/fields/pressure") << "</Attribute>\n"
       << (mesh.layout().rotation ? "    <Attribute Name=\"rotation\" AttributeType=\"Scalar\" Center=\"Node\">" + item(node, f, "/fields/rotation") + "</Attribute>\n" : std::string())
       << "   </Grid>\n";
    if (particleCounts_[s] > 0) {
      const std::string np = std::to_string(particleCounts_[s]);
      os << "   <Grid Name=\"particles\" GridType=\"Uniform\">\n"
         << "    <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << np << "\" NodesPerElement=\"1\">"
         << item(np, f, "/particles/index") << "</Topology>\n"
         << "    <Geometry GeometryType=\"" << (three ? "XYZ" : "XY") << "\">" << item(np + components, f, "/particles/position") << "</Geometry>\n"
         << "    <Attribute Name=\"material\" AttributeType=\"Scalar\" Center=\"Node\">"
         << item(np, f, "/particles/material") << "</Attribute>\n";
      if (hasDirector_)
        os << "    <Attribute Name=\"director\" AttributeType=\"Vector\" Center=\"Node\">"
           << item(np + components, f, "/particles/director") << "</Attribute>\n";
      if (hasStress_ && !three)  // (xx, yy, xy): three components, shown as a 3-vector
        os << "    <Attribute Name=\"stress\" AttributeType=\"Vector\" Center=\"Node\">"
           << item(np + " 3", f, "/particles/stress") << "</Attribute>\n";
      if (hasStress_ && three)  // (xx, yy, zz, yz, xz, xy): six components, shown as a 6-column array
        os << "    <Attribute Name=\"stress\" AttributeType=\"Matrix\" Center=\"Node\">"
           << item(np + " 6", f, "/particles/stress") << "</Attribute>\n";
      os
         << "   </Grid>\n";
    }
    os << "   </Grid>\n";
  }
  os << "  </Grid>\n </Domain>\n</Xdmf>\n";
  PetscCall(writeFileAtomically(comm_, xdmfPath(), os.str()));
  PetscFunctionReturn(0);
}

} // namespace lamina

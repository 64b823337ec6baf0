#include "lamina/ownership.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <fstream>

#include "lamina/options.hpp"

namespace lamina {

const char kSummarySignature[] = "{\n  \"status\": ";

PathKind pathKind(const std::string &path) {
  struct stat st;
  if (lstat(path.c_str(), &st) != 0) return PathKind::Missing;
  if (S_ISLNK(st.st_mode)) return PathKind::Link;
  if (S_ISDIR(st.st_mode)) return PathKind::Directory;
  return S_ISREG(st.st_mode) ? PathKind::Regular : PathKind::Other;
}

std::string canonicalPath(const std::string &path) {
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash), leaf = path.substr(slash + 1);
  char resolved[PATH_MAX];
  return std::string(realpath(dir.c_str(), resolved) ? resolved : dir) + "/" + leaf;
}

std::string outputPathProblem(const std::string &path, const std::string &signature, bool directoryComes) {
  const std::string quoted = "'" + path + "'";
  switch (pathKind(path)) {
  case PathKind::Directory: return quoted + " is a directory (a file name is needed)";
  case PathKind::Link: return quoted + " is a symbolic link (name the file itself)";
  case PathKind::Other: return quoted + " is not a regular file (a device, FIFO or socket)";
  case PathKind::Regular: {
    struct stat st;
    stat(path.c_str(), &st);
    if (st.st_mode & (S_IXUSR | S_IXGRP | S_IXOTH)) return quoted + " is an executable, not a file Lamina wrote";
    std::ifstream in(path, std::ios::binary);
    std::string head(signature.size(), '\0');
    in.read(&head[0], (std::streamsize)head.size());
    if (!in || head != signature) return quoted + " exists and is not a file Lamina wrote (name a new file, or remove it)";
    break;
  }
  case PathKind::Missing: {
    const std::string dir = canonicalPath(path).substr(0, canonicalPath(path).rfind('/'));
    if (directoryComes && pathKind(dir) == PathKind::Missing) return "";  // checked as the output directory
    if (pathKind(dir.empty() ? "/" : dir) != PathKind::Directory) return "the directory of " + quoted + " does not exist";
    if (access(dir.empty() ? "/" : dir.c_str(), W_OK | X_OK) != 0) return "cannot create " + quoted + " (no permission)";
    break;
  }
  }
  if (pathKind(path + ".tmp") != PathKind::Missing) return "'" + path + ".tmp' exists (left by an interrupted run, or another program's); remove it or name another file";
  return "";
}

PetscErrorCode requireWritableOutput(MPI_Comm comm, const std::string &path, const std::string &option, const std::string &signature, bool directoryComes) {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  char problem[2 * PETSC_MAX_PATH_LEN] = "";
  if (rank == 0) std::snprintf(problem, sizeof problem, "%s", outputPathProblem(path, signature, directoryComes).c_str());
  PetscCallMPI(MPI_Bcast(problem, sizeof problem, MPI_CHAR, 0, comm));
  PetscCheck(!problem[0], comm, kInputError, "option %s: %s", option.c_str(), problem);
  PetscFunctionReturn(0);
}

} // namespace lamina

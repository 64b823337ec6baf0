// What Lamina may write over: files it wrote itself, and nothing else.
#pragma once
#include <petscsys.h>

#include <string>

namespace lamina {

// A path as lstat sees it (a symbolic link is not followed).
enum class PathKind { Missing, Regular, Directory, Link, Other };
PathKind pathKind(const std::string &path);

// The first bytes of every summary Lamina writes.
extern const char kSummarySignature[];

// Why Lamina may not write `path`, a file the user names (-summary, -fold_csv), or "" when it may:
// the path is new (its directory exists and is writable) or holds a regular, non-executable file
// that starts with `signature` (one Lamina wrote), and no '<path>.tmp' lies beside it (the name
// every atomic write goes through, created exclusively).
// `directoryComes`: the path's directory is the output directory the run creates.
std::string outputPathProblem(const std::string &path, const std::string &signature, bool directoryComes = false);

// Collective (rank 0 looks): one line naming `option` when outputPathProblem finds one.
PetscErrorCode requireWritableOutput(MPI_Comm comm, const std::string &path, const std::string &option, const std::string &signature, bool directoryComes = false);

// The real directory and the last name of `path` (two spellings of one file compare equal).
std::string canonicalPath(const std::string &path);

} // namespace lamina

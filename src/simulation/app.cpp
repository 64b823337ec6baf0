#include "lamina/app.hpp"

#include <petscksp.h>
#include <petscsnes.h>

#include <strings.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "lamina/fault.hpp"
#include "lamina/options.hpp"
#include "lamina/simulation.hpp"

namespace lamina {
namespace {

const char kHelp[] =
    "Lamina: particle-in-cell finite elements for folding of layered rock.\n"
    "Usage: lamina -scene NAME [-options_file F] [options]; -help lists every option.\n";

// Errors the user can act on (bad input, a solve that did not converge) are reported by main as
// one line; every other error keeps PETSc's traceback.
// A file that cannot be written or read (a full disk, a permission) is the user's to act on too.
bool isUserFacing(PetscErrorCode n) {
  return isBadInput(n) || n == kInjectedFault || n == PETSC_ERR_NOT_CONVERGED || n == PETSC_ERR_FILE_WRITE || n == PETSC_ERR_FILE_OPEN || n == PETSC_ERR_FILE_READ;
}

PetscErrorCode errorHandler(MPI_Comm comm, int line, const char *fun, const char *file, PetscErrorCode n,
                            PetscErrorType p, const char *mess, void *ctx) {
  if (isUserFacing(n)) return n;
  return PetscTraceBackErrorHandler(comm, line, fun, file, n, p, mess, ctx);
}

extern "C" void onStopSignal(int signal) { requestStop(signal); }

// What batch systems send before the wall-time limit: finish the step, checkpoint, stop.
// Installed after PetscInitialize, replacing PETSc's handler for these two signals only.
void installStopHandlers() {
  struct sigaction action;
  std::memset(&action, 0, sizeof action);
  action.sa_handler = onStopSignal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGTERM, &action, nullptr);
  sigaction(SIGUSR1, &action, nullptr);
}

PetscErrorCode run(MPI_Comm comm, bool *stopped) {
  PetscFunctionBeginUser;
  Simulation simulation;
  PetscCall(simulation.setFromOptions(comm));
  PetscErrorCode ierr = simulation.setUp();
  if (!ierr && !simulation.helpOnly()) ierr = simulation.run(stopped);
  if (ierr && !everyRankArrives(comm, failureAgreementSeconds())) {
    // This rank failed alone (a NaN in its particles, say) and the others wait in a collective
    // call that will never complete: say why, leave a "failed" summary and end the job.
    PetscMPIInt rank;
    MPI_Comm_rank(comm, &rank);
    std::fprintf(stderr, "lamina: error: rank %d: %s (the other ranks are stopped)\n", (int)rank, errorText(ierr).c_str());
    simulation.recordFailure(ierr, false);
    MPI_Abort(MPI_COMM_WORLD, 1);
  }
  if (ierr) simulation.recordFailure(ierr, true);
  PetscFunctionReturn(ierr);
}

// An option name as PETSc's options files take it: '-' and then a letter (a '-' and a digit is
// a negative number, a value).
bool isOptionName(const std::string &t) { return t.size() > 1 && t[0] == '-' && std::isalpha((unsigned char)t[1]); }

// Checks one options file as PETSc will read it, and every file it includes: readable text, per
// line one option and at most one value ('#' starts a comment; an "alias" line names two
// options), no byte-order mark, no file that includes itself. "" when sound, else the problem
// with the file and line.
std::string optionsFileProblem(const std::string &path, std::vector<std::string> &including) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0) return "cannot open '" + path + "'";
  if (S_ISDIR(st.st_mode)) return "'" + path + "' is a directory";
  if (!S_ISREG(st.st_mode)) return "'" + path + "' is not a regular file (a FIFO, device or socket)";  // reading one would block
  char resolved[PATH_MAX];
  const std::string self = realpath(path.c_str(), resolved) ? resolved : path;
  if (std::find(including.begin(), including.end(), self) != including.end()) {
    std::string chain;
    for (const std::string &f : including) chain += f + " -> ";
    return "'" + path + "' includes itself (" + chain + self + ")";
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return "cannot open '" + path + "'";
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (text.find('\0') != std::string::npos) return "'" + path + "' is not a text file";
  if (text.compare(0, 3, "\xEF\xBB\xBF") == 0) return "'" + path + "' line 1: starts with a byte-order mark (save it as plain text)";
  including.push_back(self);
  std::istringstream lines(text);
  std::string line;
  for (int number = 1; std::getline(lines, line); ++number) {
    line = line.substr(0, line.find('#'));
    std::istringstream words(line);
    std::vector<std::string> tokens;
    for (std::string t; words >> t;) tokens.push_back(t);
    if (tokens.empty()) continue;
    const std::string where = "'" + path + "' line " + std::to_string(number) + ": ";
    const bool alias = strcasecmp(tokens[0].c_str(), "alias") == 0;
    if (!alias && !isOptionName(tokens[0])) return where + "'" + tokens[0] + "' is not an option (options start with '-', comments with '#')";
    if (alias && (tokens.size() < 3 || !isOptionName(tokens[1]) || !isOptionName(tokens[2]))) return where + "an alias names two options";
    for (size_t k = 1; !alias && k < tokens.size(); ++k)
      if (isOptionName(tokens[k])) return where + "two options on one line (" + tokens[0] + ", " + tokens[k] + "); one per line";
    if (tokens.size() > (alias ? 3u : 2u)) return where + "'" + tokens[alias ? 3 : 2] + "' after the value (one option and one value per line)";
    if (!alias && tokens[0] == "-options_file") {
      if (tokens.size() < 2) return where + "-options_file without a file name";
      const std::string nested = optionsFileProblem(tokens[1], including);
      if (!nested.empty()) return nested;
    }
  }
  including.pop_back();
  return "";
}

// PETSc reads -options_file inside PetscInitialize, with a multi-line error (a segfault for a
// file that includes itself), and a rank whose file is missing while the others' is not (MPMD
// launches) hangs there: check every rank's files first and agree, so that every rank exits
// and the failing rank says why.
// The environment's sources too, as PETSc reads them: PETSC_OPTIONS (its -options_file
// entries), ./.petscrc and ~/.petscrc (unless -skip_petscrc). "option X: problem" or "".
std::string optionsFileProblem(int argc, char **argv) {
  bool skipRc = false;
  for (int i = 1; i < argc; ++i) skipRc = skipRc || std::strcmp(argv[i], "-skip_petscrc") == 0;
  std::vector<std::pair<std::string, std::string>> files;  // (source, path)
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "-options_file") != 0) continue;
    if (i + 1 >= argc) return "option -options_file: no file name given";
    files.emplace_back("option -options_file", argv[i + 1]);
  }
  if (const char *env = std::getenv("PETSC_OPTIONS")) {
    std::istringstream words(env);
    std::vector<std::string> tokens;
    for (std::string t; words >> t;) tokens.push_back(t);
    for (size_t k = 0; k < tokens.size(); ++k) {
      if (tokens[k] == "-skip_petscrc") skipRc = true;
      if (tokens[k] != "-options_file") continue;
      if (k + 1 >= tokens.size()) return "environment PETSC_OPTIONS: -options_file without a file name";
      files.emplace_back("environment PETSC_OPTIONS", tokens[k + 1]);
    }
  }
  if (!skipRc) {
    struct stat st;
    if (const char *home = std::getenv("HOME"))
      if (stat((std::string(home) + "/.petscrc").c_str(), &st) == 0) files.emplace_back("file ~/.petscrc", std::string(home) + "/.petscrc");
    if (stat(".petscrc", &st) == 0) files.emplace_back("file ./.petscrc", ".petscrc");
  }
  for (const auto &[source, path] : files) {
    std::vector<std::string> including;
    const std::string problem = optionsFileProblem(path, including);
    if (!problem.empty()) return source + ": " + problem;
  }
  return "";
}

// Words on the command line that are neither an option nor an option's value (a misspelt file
// name given without -options_file, say): PETSc would ignore them. "" or the first such word.
std::string strayWord(int argc, char **argv) {
  for (int i = 1; i < argc; ++i)
    if (!isOptionName(argv[i]) && (i == 1 || !isOptionName(argv[i - 1]))) return argv[i];
  return "";
}

// For PETSc's "Unable to find requested KSP type bogus" (PC, SNES): the types it knows; else a
// pointer to -help.
std::string acceptedTypes(const std::string &message) {
  const std::pair<const char *, PetscFunctionList> lists[] = {{"requested KSP type", KSPList}, {"requested PC type", PCList}, {"requested SNES type", SNESList}};
  for (const auto &[phrase, list] : lists) {
    const char **names = nullptr;
    int n = 0;
    if (message.find(phrase) == std::string::npos || !list || PetscFunctionListGet(list, &names, &n)) continue;
    std::vector<std::string> sorted;
    for (int k = 0; k < n; ++k)
      if (names[k]) sorted.push_back(names[k]);
    PetscFree(names);
    std::sort(sorted.begin(), sorted.end());
    std::string known;
    for (const std::string &t : sorted) known += (known.empty() ? "" : ", ") + t;
    return " (known: " + known + ")";
  }
  return " (-help lists the accepted values)";
}

} // namespace

int runApplication(int argc, char **argv) {
  // Open MPI 4.1's "lockedfile" shared-file-pointer component builds its lock file name in a
  // fixed buffer: an output path longer than about 216 characters aborts every collective HDF5
  // open ("buffer overflow detected"). Lamina never uses shared file pointers, so that component
  // is excluded before MPI starts, unless the user chose the components.
  setenv("OMPI_MCA_sharedfp", "^lockedfile", 0);
  MPI_Init(&argc, &argv);
  int rank;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  std::string problem = optionsFileProblem(argc, argv);
  const std::string stray = strayWord(argc, argv);
  if (problem.empty() && !stray.empty())
    problem = "'" + stray + "' on the command line is neither an option nor an option's value (an options file is given with -options_file FILE)";
  int size, first = 0;  // the lowest failing rank says why
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int mine = problem.empty() ? size : rank;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == rank) std::fprintf(stderr, "lamina: error: %s\n", problem.c_str());
  if (first < size) {
    MPI_Finalize();
    return 1;
  }
  if (PetscInitialize(&argc, &argv, NULL, kHelp)) {
    // Rank 0 reads options files and may fail alone (a malformed file) while the others wait
    // for its broadcast: abort them all rather than hang.
    MPI_Abort(MPI_COMM_WORLD, 1);
    return 1;
  }
  PetscPushErrorHandler(errorHandler, NULL);
  installStopHandlers();
  bool stopped = false;
  PetscErrorCode ierr = run(PETSC_COMM_WORLD, &stopped);
  if (isUserFacing(ierr)) {
    std::string text = errorText(ierr);
    std::replace(text.begin(), text.end(), '\n', ' ');
    if (isBadInput(ierr) && ierr != kInputError) {  // PETSc's message names the value, not the option: find it
      std::map<std::string, std::string> given;
      std::string named;
      if (!databaseOptions(&given))
        for (const auto &[name, value] : given)
          if (!value.empty() && ((" " + text + " ").find(" " + value + " ") != std::string::npos || (" " + text).find(" " + value + ". ") != std::string::npos))
            named = named.empty() ? name + " " + value : named;
      text = (named.empty() ? std::string("a PETSc option's value") : "option " + named) + ": " + text + acceptedTypes(text);
    }
    if (rank == 0) std::fprintf(stderr, "lamina: error: %s\n", text.c_str());
  } else if (ierr) {
    MPI_Abort(PETSC_COMM_WORLD, (int)ierr);
  }
  PetscPopErrorHandler();
  PetscFinalize();
  MPI_Finalize();
  return ierr ? 1 : stopped ? kStoppedBySignal : 0;
}

} // namespace lamina

#include "lamina/app.hpp"

#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>
#include <sys/stat.h>

#include "lamina/options.hpp"
#include "lamina/simulation.hpp"

namespace lamina {
namespace {

const char kHelp[] =
    "Lamina: particle-in-cell finite elements for folding of layered rock.\n"
    "Usage: lamina -scene NAME [-options_file F] [options]; -help lists every option.\n";

// Errors the user can act on (bad input, a solve that did not converge) are reported by main as
// one line; every other error keeps PETSc's traceback.
bool isUserFacing(PetscErrorCode n) { return n == kInputError || n == PETSC_ERR_NOT_CONVERGED; }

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
  if (ierr) simulation.recordFailure(ierr);  // no failure leaves a "running" summary
  PetscFunctionReturn(ierr);
}

// PETSc reads -options_file inside PetscInitialize, with a multi-line error, and a rank whose
// file is missing while the others' is not (MPMD launches) hangs there: check every rank's
// files first and agree, so that every rank exits and the failing rank says why.
std::string optionsFileProblem(int argc, char **argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "-options_file") != 0) continue;
    const char *path = i + 1 < argc ? argv[i + 1] : nullptr;
    if (!path) return "no file name given";
    struct stat st;
    if (stat(path, &st) != 0) return std::string("cannot open '") + path + "'";
    if (S_ISDIR(st.st_mode)) return std::string("'") + path + "' is a directory";
    FILE *f = std::fopen(path, "rb");
    if (!f) return std::string("cannot open '") + path + "'";
    char buffer[4096];
    const size_t n = std::fread(buffer, 1, sizeof buffer, f);
    std::fclose(f);
    if (std::memchr(buffer, 0, n)) return std::string("'") + path + "' is not a text file";
  }
  return "";
}

} // namespace

int runApplication(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  int rank;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  const std::string problem = optionsFileProblem(argc, argv);
  int size, first = 0;  // the lowest failing rank says why
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  int mine = problem.empty() ? size : rank;
  MPI_Allreduce(&mine, &first, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  if (first == rank) std::fprintf(stderr, "lamina: error: option -options_file: %s\n", problem.c_str());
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
    const char *text;
    char *specific = nullptr;
    PetscErrorMessage(ierr, &text, &specific);
    if (rank == 0) std::fprintf(stderr, "lamina: error: %s\n", specific ? specific : text);
  } else if (ierr) {
    MPI_Abort(PETSC_COMM_WORLD, (int)ierr);
  }
  PetscPopErrorHandler();
  PetscFinalize();
  MPI_Finalize();
  return ierr ? 1 : stopped ? kStoppedBySignal : 0;
}

} // namespace lamina

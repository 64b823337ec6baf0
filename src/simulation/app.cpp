#include "lamina/app.hpp"

#include <csignal>
#include <cstdio>
#include <cstring>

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
  PetscCall(simulation.setUp());
  PetscCall(simulation.run(stopped));
  PetscFunctionReturn(0);
}

// PETSc reads -options_file inside PetscInitialize with a multi-line error; check it first.
bool optionsFilesReadable(int argc, char **argv, int rank) {
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "-options_file") != 0) continue;
    const char *path = i + 1 < argc ? argv[i + 1] : nullptr;
    FILE *f = path ? std::fopen(path, "r") : nullptr;
    if (!f) {
      if (rank == 0) std::fprintf(stderr, "lamina: error: option -options_file: cannot open '%s'\n", path ? path : "(missing name)");
      return false;
    }
    std::fclose(f);
  }
  return true;
}

} // namespace

int runApplication(int argc, char **argv) {
  MPI_Init(&argc, &argv);
  int rank;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  if (!optionsFilesReadable(argc, argv, rank)) {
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

#include "lamina/fault.hpp"

#include <unistd.h>

#include <cstring>

#include "lamina/options.hpp"

namespace lamina {

std::string errorText(PetscErrorCode error) {
  const char *text = nullptr;
  char *specific = nullptr;
  PetscErrorMessage(error, &text, &specific);
  return specific && specific[0] ? specific : text ? text : "error";
}

double failureAgreementSeconds() {
  static double seconds = -1;
  if (seconds < 0) {
    PetscReal given = 10;
    PetscBool set = PETSC_FALSE;
    if (PetscOptionsGetReal(NULL, NULL, "-fault_agreement_seconds", &given, &set) || !set || !(given > 0) || given > 3600) given = 10;
    seconds = (double)given;
  }
  return seconds;
}

bool everyRankArrives(MPI_Comm comm, double seconds) {
  static bool failedBefore = false;  // the ranks did not agree once: the job is ending, no second wait
  if (failedBefore) return false;
  MPI_Request request;
  if (MPI_Ibarrier(comm, &request) != MPI_SUCCESS) return false;
  const double start = MPI_Wtime();
  int done = 0;
  while (!done) {
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done || MPI_Wtime() - start > seconds) break;
    usleep(2000);
  }
  failedBefore = !done;
  return done != 0;  // a barrier left pending: the process is about to abort
}

PetscErrorCode faultPoint(MPI_Comm comm, const char *phase) {
  static bool read = false;
  static char chosen[64] = "";
  static PetscInt rank = 1, count = 1;
  PetscFunctionBeginUser;
  if (!read) {
    PetscCall(PetscOptionsGetString(NULL, NULL, "-fault_inject", chosen, sizeof chosen, NULL));
    PetscCall(PetscOptionsGetInt(NULL, NULL, "-fault_rank", &rank, NULL));
    PetscCall(PetscOptionsGetInt(NULL, NULL, "-fault_count", &count, NULL));
    read = true;
  }
  if (!chosen[0] || std::strcmp(chosen, phase) != 0 || --count > 0) PetscFunctionReturn(0);
  PetscMPIInt me;
  PetscCallMPI(MPI_Comm_rank(comm, &me));
  PetscCheck(me != rank, PETSC_COMM_SELF, kInjectedFault, "injected fault (-fault_inject %s) on rank %d", phase, (int)me);
  PetscFunctionReturn(0);
}

} // namespace lamina

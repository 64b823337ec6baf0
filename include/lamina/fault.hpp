// Failure across ranks: a bounded wait for every rank (so that no error on one rank alone hangs
// the job in a collective call) and the test hook that raises an error on one rank at a chosen
// phase (-fault_inject PHASE -fault_rank R).
#pragma once

#include <petscsys.h>

#include <string>

namespace lamina {

// True when every rank of comm reaches this call within `seconds` (a non-blocking barrier that
// is polled); false when some rank does not come, e.g. it is waiting in another collective
// call because the error that brought this rank here was raised on this rank alone.
bool everyRankArrives(MPI_Comm comm, double seconds);

// The message of the last error raised with code `error` (its specific text, else PETSc's
// generic one): what the one-line reports, the summary's reason and re-raised errors show.
std::string errorText(PetscErrorCode error);

// The wait before a rank that failed alone ends the job (MPI_Abort): the same for the
// destructors that would close a file collectively and for the top level. 10 s, or the test
// hook -fault_agreement_seconds (read once).
double failureAgreementSeconds();

// Test hook: when the run was started with -fault_inject PHASE (checkpoint_read,
// checkpoint_write, output, migration, solve) and this is rank -fault_rank (default 1), raises
// an error here on that rank alone, the -fault_count-th time (default 1) the phase comes. Read
// once from the options database.
// The error is kInjectedFault: a failure of the run (as a full disk or a dead node would be),
// not bad input.
PetscErrorCode faultPoint(MPI_Comm comm, const char *phase);
constexpr PetscErrorCode kInjectedFault = PETSC_ERR_USER;

// Bad input: Lamina's own refusals, and PETSc's for an option value it does not take (a type
// name it does not know, a number out of range). A run refused so writes nothing.
inline bool isBadInput(PetscErrorCode n) { return n == PETSC_ERR_USER_INPUT || n == PETSC_ERR_ARG_UNKNOWN_TYPE || n == PETSC_ERR_ARG_OUTOFRANGE; }

} // namespace lamina

// Lamina's option layer. Every option a module reads goes through the LaminaOptions* calls
// (inside PetscOptionsBegin/End, same arguments as PETSc's), which check the raw text strictly
// before PETSc parses it: non-numeric text, empty values, out-of-range integers, non-finite
// reals and unknown enum values get one line naming the option and what it accepts. Each call
// also records the option in a registry: close-match suggestions for unused options and the
// list the fuzz test drives (-list_options). Plus validation helpers for parsed values.
#pragma once
#include <petscsys.h>

#include <map>
#include <string>
#include <vector>

namespace lamina {

// Error code for bad user input: reported as one line by main, without a PETSc traceback.
constexpr PetscErrorCode kInputError = PETSC_ERR_USER_INPUT;
// Largest magnitude a real option may have (viscosities in Pa s stay below 1e30).
constexpr double kLargestReal = 1e50;

PetscErrorCode requirePositive(MPI_Comm comm, const char *option, PetscReal value);
PetscErrorCode requireFinite(MPI_Comm comm, const char *option, PetscReal value);
PetscErrorCode requireAtLeast(MPI_Comm comm, const char *option, PetscInt value, PetscInt least);

struct OptionInfo {
  std::string name;  // with its prefix: "-fold_q"
  std::string type;  // real, int, bool, string, enum
  std::vector<std::string> choices;  // enum values
};
// Every option registered so far (in order of first registration).
const std::vector<OptionInfo> &registeredOptions();

PetscErrorCode optionReal(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscReal current,
                          PetscReal *value, PetscBool *set);
PetscErrorCode optionInt(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscInt current,
                         PetscInt *value, PetscBool *set);
PetscErrorCode optionBool(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscBool current,
                          PetscBool *value, PetscBool *set);
PetscErrorCode optionString(PetscOptionItems *items, const char opt[], const char text[], const char man[], const char current[],
                            char *value, size_t len, PetscBool *set);
PetscErrorCode optionEList(PetscOptionItems *items, const char opt[], const char text[], const char man[], const char *const *list,
                           PetscInt ntext, const char current[], PetscInt *value, PetscBool *set);

// Options as (name, value) pairs from PETSc's "-name value ..." text (PetscOptionsGetAll): a
// token starting with '-' and a letter begins a name, anything else (negative numbers too) is
// a value; a name without a value has "". databaseOptions() reads the database itself.
std::map<std::string, std::string> parseOptions(const std::string &text);
PetscErrorCode databaseOptions(std::map<std::string, std::string> *options);

// PETSc parses its solvers' options itself, with a traceback that does not name the option:
// every option under `prefix` whose name ends in a numeric setting PETSc's KSP/PC read
// (_rtol, _atol, _max_it, _restart, _threshold, ...) is checked here first, with the same rules.
PetscErrorCode checkSolverNumbers(MPI_Comm comm, const char *prefix);

// Options nobody read (PetscOptionsLeft): one line naming each, with the closest registered
// option where one is near; solverToo: also -stokes_* and -snes_* (PETSc reads the nested solvers' options
// only when they are set up, i.e. in the first solve). allowUnused turns the error into a warning.
PetscErrorCode checkUnusedOptions(MPI_Comm comm, bool solverToo, bool allowUnused);

} // namespace lamina

#define LaminaOptionsReal(a, b, c, d, e, f) ::lamina::optionReal(PetscOptionsObject, a, b, c, d, e, f)
#define LaminaOptionsInt(a, b, c, d, e, f) ::lamina::optionInt(PetscOptionsObject, a, b, c, d, e, f)
#define LaminaOptionsBool(a, b, c, d, e, f) ::lamina::optionBool(PetscOptionsObject, a, b, c, d, e, f)
#define LaminaOptionsString(a, b, c, d, e, f, g) ::lamina::optionString(PetscOptionsObject, a, b, c, d, e, f, g)
#define LaminaOptionsEList(a, b, c, d, e, f, g, h) ::lamina::optionEList(PetscOptionsObject, a, b, c, d, e, f, g, h)

#include "lamina/options.hpp"

namespace lamina {

PetscErrorCode requireFinite(MPI_Comm comm, const char *option, PetscReal value) {
  PetscFunctionBeginUser;
  PetscCheck(!PetscIsInfOrNanReal(value), comm, kInputError, "option %s must be finite, got %g",
             option, (double)value);
  PetscFunctionReturn(0);
}

PetscErrorCode requirePositive(MPI_Comm comm, const char *option, PetscReal value) {
  PetscFunctionBeginUser;
  PetscCheck(!PetscIsInfOrNanReal(value) && value > 0, comm, kInputError,
             "option %s must be positive and finite, got %g", option, (double)value);
  PetscFunctionReturn(0);
}

PetscErrorCode requireAtLeast(MPI_Comm comm, const char *option, PetscInt value, PetscInt least) {
  PetscFunctionBeginUser;
  PetscCheck(value >= least, comm, kInputError, "option %s must be >= %" PetscInt_FMT ", got %" PetscInt_FMT,
             option, least, value);
  PetscFunctionReturn(0);
}

} // namespace lamina

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <regex>
#include <set>
#include <sstream>

namespace lamina {

namespace {

std::vector<OptionInfo> &registry() {
  static std::vector<OptionInfo> r;
  return r;
}

std::string fullName(PetscOptionItems *items, const char opt[]) {
  return "-" + std::string(items->prefix ? items->prefix : "") + std::string(opt + 1);
}

void record(const std::string &name, const char *type, std::vector<std::string> choices = {}) {
  for (const OptionInfo &o : registry())
    if (o.name == name) return;
  registry().push_back({name, type, std::move(choices)});
}

// The raw text of an option if it is set (nullptr value: given without one).
PetscErrorCode rawValue(PetscOptionItems *items, const char opt[], bool *found, std::string *text) {
  PetscFunctionBeginUser;
  const char *value = nullptr;
  PetscBool f;
  PetscCall(PetscOptionsFindPair(items->options, items->prefix, opt, &value, &f));
  *found = f;
  *text = value ? value : "";
  PetscFunctionReturn(0);
}

bool lowerEquals(const std::string &a, const char *b) {
  if (a.size() != std::strlen(b)) return false;
  for (size_t i = 0; i < a.size(); ++i)
    if (std::tolower((unsigned char)a[i]) != std::tolower((unsigned char)b[i])) return false;
  return true;
}

size_t editDistance(const std::string &a, const std::string &b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diagonal = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// PETSc's solver options Lamina's presets use, under the prefixes of its splits: candidates for
// "did you mean" (PETSc keeps no list of the names its objects read).
std::vector<std::string> solverNames() {
  static const char *suffixes[] = {"ksp_type", "ksp_rtol", "ksp_atol", "ksp_max_it", "ksp_monitor", "ksp_monitor_true_residual",
                                   "ksp_converged_reason", "ksp_view", "ksp_gmres_restart", "ksp_norm_type",
                                   "ksp_initial_guess_nonzero", "pc_type", "pc_factor_mat_solver_type", "pc_fieldsplit_type",
                                   "pc_fieldsplit_schur_fact_type", "pc_fieldsplit_schur_precondition", "pc_hypre_type",
                                   "pc_hypre_boomeramg_coarsen_type", "pc_hypre_boomeramg_interp_type", "pc_hypre_boomeramg_P_max",
                                   "pc_hypre_boomeramg_agg_nl", "pc_hypre_boomeramg_agg_num_paths",
                                   "pc_hypre_boomeramg_strong_threshold", "pc_hypre_boomeramg_grid_sweeps_all",
                                   "pc_hypre_boomeramg_relax_type_all", "pc_hypre_boomeramg_max_levels",
                                   "pc_hypre_boomeramg_cycle_type", "pc_gamg_threshold", "pc_mg_levels", "mat_mumps_icntl_14",
                                   "pc_lsc_scale_diag"};
  static const char *prefixes[] = {"-stokes_", "-stokes_fieldsplit_u_", "-stokes_fieldsplit_p_", "-stokes_fieldsplit_phi_p_",
                                   "-stokes_fieldsplit_phi_p_rotation_"};
  std::vector<std::string> out;
  for (const char *p : prefixes)
    for (const char *s : suffixes) out.push_back(std::string(p) + s);
  return out;
}

std::string closestOption(const std::string &name) {
  std::vector<std::string> candidates = solverNames();
  for (const OptionInfo &o : registry()) candidates.push_back(o.name);
  std::string best;
  size_t bestDistance = std::max<size_t>(2, name.size() / 5) + 1;  // a typo, not another option
  for (const std::string &c : candidates) {
    const size_t d = editDistance(name, c);
    if (d < bestDistance) bestDistance = d, best = c;
  }
  return best;
}

// The number of materials the scene registered (-mat_<k>_eta for k = 0 .. n-1).
int registeredMaterials() {
  int n = 0;
  static const std::regex eta("^-mat_([0-9]+)_eta$");
  for (const OptionInfo &o : registry()) {
    std::smatch m;
    if (std::regex_match(o.name, m, eta)) n = std::max(n, std::stoi(m[1]) + 1);
  }
  return n;
}

} // namespace

const std::vector<OptionInfo> &registeredOptions() { return registry(); }

namespace {

// What is wrong with the text of a real / an integer option value ("" when nothing is).
std::string realProblem(const std::string &raw) {
  if (raw.empty()) return "no value given (expected a real number)";
  char *end = nullptr;
  const double v = std::strtod(raw.c_str(), &end);
  if (!end || *end != 0) return "expected a real number, got '" + raw + "'";
  if (!std::isfinite(v)) return "expected a finite real number, got '" + raw + "'";
  // No physical input comes near this; beyond it products of two values can overflow.
  char text[96];
  std::snprintf(text, sizeof text, "%s is out of range (|value| <= %g)", raw.c_str(), kLargestReal);
  return std::fabs(v) <= kLargestReal ? "" : text;
}

std::string intProblem(const std::string &raw) {
  if (raw.empty()) return "no value given (expected an integer)";
  char *end = nullptr;
  errno = 0;
  const long long v = std::strtoll(raw.c_str(), &end, 10);
  if (!end || *end != 0) return "expected an integer, got '" + raw + "'";
  if (errno == ERANGE || v < PETSC_MIN_INT || v > PETSC_MAX_INT)
    return raw + " is out of the integer range [" + std::to_string(PETSC_MIN_INT) + ", " + std::to_string(PETSC_MAX_INT) + "]";
  return "";
}

// The common start of every option call: its full name (recorded in the registry) and, when
// it is set, its raw text.
PetscErrorCode lookUp(PetscOptionItems *items, const char opt[], const char *type, std::vector<std::string> choices, std::string *name,
                      bool *found, std::string *raw) {
  PetscFunctionBeginUser;
  *name = fullName(items, opt);
  record(*name, type, std::move(choices));
  PetscCall(rawValue(items, opt, found, raw));
  PetscFunctionReturn(0);
}

} // namespace

PetscErrorCode optionReal(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscReal current,
                          PetscReal *value, PetscBool *set) {
  PetscFunctionBeginUser;
  std::string name, raw;
  bool found;
  PetscCall(lookUp(items, opt, "real", {}, &name, &found, &raw));
  const std::string problem = found ? realProblem(raw) : "";
  PetscCheck(problem.empty(), items->comm, kInputError, "option %s: %s", name.c_str(), problem.c_str());
  PetscCall(PetscOptionsReal_Private(items, opt, text, man, current, value, set));
  PetscFunctionReturn(0);
}

PetscErrorCode optionInt(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscInt current,
                         PetscInt *value, PetscBool *set) {
  PetscFunctionBeginUser;
  std::string name, raw;
  bool found;
  PetscCall(lookUp(items, opt, "int", {}, &name, &found, &raw));
  const std::string problem = found ? intProblem(raw) : "";
  PetscCheck(problem.empty(), items->comm, kInputError, "option %s: %s", name.c_str(), problem.c_str());
  PetscCall(PetscOptionsInt_Private(items, opt, text, man, current, value, set, PETSC_MIN_INT, PETSC_MAX_INT));
  PetscFunctionReturn(0);
}

PetscErrorCode optionBool(PetscOptionItems *items, const char opt[], const char text[], const char man[], PetscBool current,
                          PetscBool *value, PetscBool *set) {
  PetscFunctionBeginUser;
  std::string name, raw;
  bool found;
  PetscCall(lookUp(items, opt, "bool", {}, &name, &found, &raw));
  if (found && !raw.empty()) {  // a bare flag means true
    bool ok = false;
    for (const char *word : {"1", "0", "true", "false", "yes", "no", "on", "off"}) ok = ok || lowerEquals(raw, word);
    PetscCheck(ok, items->comm, kInputError, "option %s: expected true or false, got '%s'", name.c_str(), raw.c_str());
  }
  PetscCall(PetscOptionsBool_Private(items, opt, text, man, current, value, set));
  PetscFunctionReturn(0);
}

PetscErrorCode optionString(PetscOptionItems *items, const char opt[], const char text[], const char man[], const char current[],
                            char *value, size_t len, PetscBool *set) {
  PetscFunctionBeginUser;
  std::string name, raw;
  bool found;
  PetscCall(lookUp(items, opt, "string", {}, &name, &found, &raw));
  if (found) {
    PetscCheck(!raw.empty(), items->comm, kInputError, "option %s: no value given", name.c_str());
    PetscCheck(raw.size() < len, items->comm, kInputError, "option %s: value longer than %zu characters", name.c_str(), len - 1);
  }
  PetscCall(PetscOptionsString_Private(items, opt, text, man, current, value, len, set));
  PetscFunctionReturn(0);
}

PetscErrorCode optionEList(PetscOptionItems *items, const char opt[], const char text[], const char man[], const char *const *list,
                           PetscInt ntext, const char current[], PetscInt *value, PetscBool *set) {
  PetscFunctionBeginUser;
  const std::vector<std::string> choices(list, list + ntext);
  std::string name, raw, accepted;
  for (const std::string &c : choices) accepted += (accepted.empty() ? "" : ", ") + c;
  bool found;
  PetscCall(lookUp(items, opt, "enum", choices, &name, &found, &raw));
  if (found) {
    bool ok = false;
    for (const std::string &c : choices) ok = ok || lowerEquals(raw, c.c_str());
    PetscCheck(ok, items->comm, kInputError, "option %s: unknown value '%s' (accepted: %s)", name.c_str(), raw.c_str(), accepted.c_str());
  }
  PetscCall(PetscOptionsEList_Private(items, opt, text, man, list, ntext, current, value, set));
  PetscFunctionReturn(0);
}

std::map<std::string, std::string> parseOptions(const std::string &text) {
  std::map<std::string, std::string> out;
  std::istringstream in(text);
  std::string token, name;
  while (in >> token) {
    if (token.size() > 1 && token[0] == '-' && std::isalpha((unsigned char)token[1])) {
      name = token;
      out[name] = "";
    } else if (!name.empty()) {
      out[name] += (out[name].empty() ? "" : " ") + token;
    }
  }
  return out;
}

PetscErrorCode databaseOptions(std::map<std::string, std::string> *options) {
  PetscFunctionBeginUser;
  char *all;
  PetscCall(PetscOptionsGetAll(NULL, &all));
  *options = parseOptions(all);
  PetscCall(PetscFree(all));
  PetscFunctionReturn(0);
}

PetscErrorCode checkSolverNumbers(MPI_Comm comm, const char *prefix) {
  PetscFunctionBeginUser;
  static const char *reals[] = {"_rtol", "_atol", "_divtol", "_threshold", "_strong_threshold", "_trunc_factor", "_relax_weight_all",
                                "_outer_relax_weight_all", "_scale"};
  static const char *ints[] = {"_max_it", "_restart", "_P_max", "_agg_nl", "_agg_num_paths", "_grid_sweeps_all", "_max_levels", "_levels",
                               "_icntl_14", "_max_iter"};
  std::map<std::string, std::string> options;
  PetscCall(databaseOptions(&options));
  const std::string start = std::string("-") + prefix;
  auto endsWith = [](const std::string &s, const char *e) {
    const size_t n = std::strlen(e);
    return s.size() >= n && s.compare(s.size() - n, n, e) == 0;
  };
  for (const auto &[name, value] : options) {
    if (name.compare(0, start.size(), start) != 0) continue;
    std::string problem;
    for (const char *e : reals)
      if (endsWith(name, e)) problem = realProblem(value);
    for (const char *e : ints)
      if (endsWith(name, e)) problem = intProblem(value);
    PetscCheck(problem.empty(), comm, kInputError, "option %s: %s", name.c_str(), problem.c_str());
  }
  PetscFunctionReturn(0);
}

PetscErrorCode checkUnusedOptions(MPI_Comm comm, bool solverToo, bool allowUnused) {
  PetscFunctionBeginUser;
  PetscInt n;
  char **names, **values;
  PetscCall(PetscOptionsLeftGet(NULL, &n, &names, &values));
  std::string report;
  const int materials = registeredMaterials();
  static const std::regex indexed("^-mat_([0-9]+)_.*");
  for (PetscInt i = 0; i < n; ++i) {
    const std::string name = std::string("-") + names[i];
    if (!solverToo && (name.compare(0, 8, "-stokes_") == 0 || name.compare(0, 6, "-snes_") == 0)) continue;
    std::string item = name;
    std::smatch m;
    if (std::regex_match(name, m, indexed) && std::stoi(m[1]) >= materials) {
      item += " (the scene has materials 0.." + std::to_string(materials - 1) + ")";
    } else {
      const std::string near = closestOption(name);
      if (!near.empty()) item += " (did you mean " + near + "?)";
    }
    report += (report.empty() ? "" : ", ") + item;
  }
  PetscCall(PetscOptionsLeftRestore(NULL, &n, &names, &values));
  if (report.empty()) PetscFunctionReturn(0);
  if (allowUnused) PetscCall(PetscPrintf(comm, "lamina: warning: options not used by this run: %s\n", report.c_str()));
  else
    SETERRQ(comm, kInputError, "options not used by this run: %s; -allow_unused_options runs anyway", report.c_str());
  PetscFunctionReturn(0);
}

} // namespace lamina

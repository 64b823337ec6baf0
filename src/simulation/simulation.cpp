#include "lamina/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <map>
#include <sstream>
#include <fcntl.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <chrono>
#include <climits>
#include <fstream>
#include <iterator>
#include <random>

#include "lamina/archive.hpp"
#include "lamina/fault.hpp"
#include "lamina/log.hpp"
#include "lamina/options.hpp"
#include "lamina/ownership.hpp"
#include "lamina/particle_stress.hpp"
#include "lamina/summary.hpp"

namespace lamina {

namespace {

volatile std::sig_atomic_t gStopSignal = 0;

// A state vector from a velocity at the nodes and, if given, a pressure at the element
// centroids (the constant pressure mode; Q2-P1disc's slopes 0); otherwise the pressure is zero.
PetscErrorCode fillState(const Mesh &mesh, const std::function<void(const double x[2], double v[2])> &velocity,
                         const std::function<double(const double x[2])> &pressure, Vec state) {
  PetscFunctionBeginUser;
  Vec u, p;
  PetscCall(DMCompositeGetAccess(mesh.pack(), state, &u, &p));
  PetscCall(VecZeroEntries(p));
  PetscScalar *a;
  PetscCall(VecGetArray(u, &a));
  PetscInt s[3], n[3];
  for (int d = 0; d < 3; ++d) mesh.ownedNodes(d, &s[d], &n[d]);
  const PetscInt dofs = mesh.nodalDofs();
  for (PetscInt l = s[2], k = 0; l < s[2] + n[2]; ++l)
    for (PetscInt j = s[1]; j < s[1] + n[1]; ++j)
      for (PetscInt i = s[0]; i < s[0] + n[0]; ++i, ++k) {
        double v[3] = {0, 0, 0};
        velocity(mesh.nodeCoordinates(mesh.localNodeIndex(i, j, l)), v);
        for (int d = 0; d < mesh.dim(); ++d) a[dofs * k + d] = v[d];
      }
  PetscCall(VecRestoreArray(u, &a));
  if (pressure) {
    PetscScalar *pa;
    PetscCall(VecGetArray(p, &pa));
    const int nodes = (int)mesh.nodesPerElement(), dim = mesh.dim();
    const PetscInt nc = mesh.cellDofs();
    PetscInt ids[kMaxNodes<3>];
    mesh.forOwnedElements([&](const PetscInt e[3]) {
      mesh.elementNodes(e, ids);
      double c[3] = {0, 0, 0};
      for (int n = 0; n < nodes; ++n)
        for (int d = 0; d < dim; ++d) c[d] += mesh.nodeCoordinates(ids[n])[d] / nodes;
      pa[mesh.cellLocalIndex(e[0], e[1], e[2]) * nc] = pressure(c);
    });
    PetscCall(VecRestoreArray(p, &pa));
  }
  PetscCall(DMCompositeRestoreAccess(mesh.pack(), state, &u, &p));
  PetscFunctionReturn(0);
}

// The velocity of a scene without a Stokes solve at time t; the pressure part is zero.
PetscErrorCode fillPrescribedVelocity(const Mesh &mesh, const Scene &scene, PetscReal time, Vec state) {
  PetscFunctionBeginUser;
  PetscCall(fillState(mesh, [&](const double x[2], double v[2]) { scene.prescribedVelocity(x, time, v); }, nullptr, state));
  PetscFunctionReturn(0);
}

// The scene's background flow (Scene::backgroundFlow), the initial guess of its solves.
PetscErrorCode fillBackgroundFlow(const Mesh &mesh, const Scene &scene, Vec state) {
  PetscFunctionBeginUser;
  double unused;
  const auto pressure = [&](const double x[2]) {
    double v[2], p;
    scene.backgroundFlow(x, v, &p);
    return p;
  };
  PetscCall(fillState(mesh, [&](const double x[2], double v[2]) { scene.backgroundFlow(x, v, &unused); }, pressure, state));
  PetscFunctionReturn(0);
}

// Courant step: the fastest node travels `courant` of the smallest element side.
PetscErrorCode courantStep(const Mesh &mesh, const PetscScalar *localVelocity, PetscReal courant, PetscReal *dt) {
  PetscFunctionBeginUser;
  double local[2] = {0, PETSC_MAX_REAL}, global[2];
  for (PetscInt n = 0; n < mesh.ghostedNodes(); ++n) {
    const PetscScalar *v = &localVelocity[mesh.nodalDofs() * n];
    const double speed = mesh.dim() == 2 ? std::hypot(PetscRealPart(v[0]), PetscRealPart(v[1]))
                                         : std::sqrt(PetscRealPart(v[0]) * PetscRealPart(v[0]) + PetscRealPart(v[1]) * PetscRealPart(v[1]) + PetscRealPart(v[2]) * PetscRealPart(v[2]));
    local[0] = std::max(local[0], speed);
  }
  global[1] = mesh.minElementSide();
  PetscCall(MPIU_Allreduce(&local[0], &global[0], 1, MPI_DOUBLE, MPI_MAX, mesh.comm()));
  *dt = global[0] > 0 ? courant * global[1] / global[0] : PETSC_MAX_REAL;
  PetscFunctionReturn(0);
}

// Options a restart may change: the solver, output, end of the run, diagnostics and PETSc's
// own run-time options. Everything else defines the physics or the discretisation.
bool changeableOnRestart(const std::string &name) {
  static const char *prefixes[] = {"-stokes_", "-snes_", "-nonlinear_", "-output_", "-summary", "-checkpoint_", "-restart", "-overwrite", "-fault_", "-max_steps", "-max_time",
                                   "-max_shortening", "-log", "-malloc", "-memory_view", "-options_", "-help", "-info",
                                   "-simulation_view", "-picard_monitor", "-fold_csv", "-no_signal_handler", "-on_error",
                                   "-history", "-use_gpu_aware_mpi", "-mpi_", "-viewer_", "-check_pointer", "-fp_trap",
                                   "-objects_dump", "-skip_petscrc", "-vecscatter_", "-error_output", "-get_total_flops",
                                   "-version", "-nox", "-saws", "-display"};
  for (const char *p : prefixes)
    if (name.compare(0, std::strlen(p), p) == 0) return true;
  return false;
}

bool sameValue(const std::string &a, const std::string &b) {
  if (a == b) return true;
  char *ea, *eb;
  const double x = std::strtod(a.c_str(), &ea), y = std::strtod(b.c_str(), &eb);
  return !a.empty() && !b.empty() && *ea == 0 && *eb == 0 && x == y;
}

// -restart PATH: the checkpoint file, or the directory holding checkpoint.h5.
// -restart names a checkpoint file, the directory holding checkpoint.h5, or a run's output
// directory (its checkpoint/checkpoint.h5), as LaMEM and pTatin3d users restart from the run.
std::string checkpointFile(const std::string &path) {
  struct stat st;
  if (stat(path.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) return path;
  const std::string inRun = path + "/checkpoint/checkpoint.h5";
  if (stat((path + "/checkpoint.h5").c_str(), &st) != 0 && stat(inRun.c_str(), &st) == 0) return inRun;
  return path + "/checkpoint.h5";
}

// The directory a checkpoint was written to: DIR of DIR/checkpoint/checkpoint.h5 ("" when the
// file lies elsewhere).
std::string checkpointHome(const std::string &file) {
  const size_t slash = file.rfind('/');
  const std::string parent = slash == std::string::npos ? "." : file.substr(0, slash);
  const size_t up = parent.rfind('/');
  if (parent.substr(up == std::string::npos ? 0 : up + 1) != "checkpoint") return "";
  return up == std::string::npos ? "." : parent.substr(0, up);
}

// A run's id: 16 hex digits from the clock, the process and the host, drawn on rank 0.
PetscErrorCode newRunId(MPI_Comm comm, std::string *id) {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  char text[17] = "";
  if (rank == 0) {
    char host[256] = "";
    gethostname(host, sizeof host - 1);
    std::random_device entropy;
    const unsigned long long mix = (unsigned long long)std::chrono::high_resolution_clock::now().time_since_epoch().count() ^
                                   ((unsigned long long)getpid() << 32) ^ std::hash<std::string>()(host) ^ ((unsigned long long)entropy() << 16);
    std::snprintf(text, sizeof text, "%016llx", mix);
  }
  PetscCallMPI(MPI_Bcast(text, sizeof text, MPI_CHAR, 0, comm));
  *id = text;
  PetscFunctionReturn(0);
}

// Before any option is read: the checkpoint's options become this run's, except those the
// command line changes; changing a physics option is refused.
PetscErrorCode inheritCheckpointOptions(MPI_Comm comm, const std::string &file) {
  PetscFunctionBeginUser;
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm, &rank));
  int readable = 1;
  if (rank == 0) {  // (stat first: opening a FIFO would block; Archive::open names what is not a regular file)
    struct stat st;
    readable = stat(file.c_str(), &st) == 0 && (!S_ISREG(st.st_mode) || access(file.c_str(), R_OK) == 0);
  }
  PetscCallMPI(MPI_Bcast(&readable, 1, MPI_INT, 0, comm));
  PetscCheck(readable, comm, kInputError, "option -restart: cannot open checkpoint '%s'", file.c_str());
  std::unique_ptr<Archive> ar;
  PetscCall(Archive::open(comm, file, false, &ar));
  bool complete = false;
  PetscCall(ar->has("run/complete", &complete));
  PetscCheck(complete, comm, kInputError, "option -restart: '%s' is not a complete Lamina checkpoint", file.c_str());
  std::string stored;
  PetscCall(ar->text("run/options", &stored));
  PetscCall(ar->close());
  std::map<std::string, std::string> now;
  PetscCall(databaseOptions(&now));
  const std::map<std::string, std::string> before = parseOptions(stored);
  for (const auto &[name, value] : now) {
    if (changeableOnRestart(name)) continue;
    const auto it = before.find(name);
    PetscCheck(it != before.end() || value == "false", comm, kInputError,
               "option %s: not set in the run that wrote the checkpoint (a restart may change solver, output and end options only)", name.c_str());
    PetscCheck(it == before.end() || sameValue(it->second, value), comm, kInputError,
               "option %s: the checkpoint was written with '%s', this run has '%s' (a restart may change solver, output and end options only)",
               name.c_str(), it->second.c_str(), value.c_str());
  }
  // Where the run wrote: the checkpoint's own directory (a copied or moved run continues where
  // its checkpoint now lies, never in the original), and a summary or series it wrote there
  // moves with it; one it wrote elsewhere is not inherited (this invocation names it again).
  const std::string home = checkpointHome(file);
  const auto storedDir = before.find("-output_dir");
  const std::string writtenIn = canonicalPath((storedDir == before.end() ? std::string(OutputOptions().directory) : storedDir->second) + "/x");
  const std::string writtenPrefix = writtenIn.substr(0, writtenIn.size() - 1);
  for (const auto &[name, stored] : before) {
    // -overwrite is this invocation's decision alone (never inherited into another directory),
    // and so are the test hooks.
    if (now.count(name) || name == "-restart" || name == "-overwrite" || name == "-output_lock_takeover" || name.rfind("-fault_", 0) == 0) continue;
    std::string value = stored;
    if (name == "-output_dir" && !home.empty()) value = home;
    if ((name == "-summary" || name == "-fold_csv") && !value.empty()) {
      const std::string c = canonicalPath(value);
      const bool inside = c.compare(0, writtenPrefix.size(), writtenPrefix) == 0;
      if (!inside || home.empty()) {
        PetscCall(PetscPrintf(comm, "lamina: note: option %s '%s' of the checkpointed run is not inherited (it lies outside its output directory); give it again to write it\n",
                              name.c_str(), value.c_str()));
        continue;
      }
      value = home + "/" + c.substr(writtenPrefix.size());
    }
    PetscCall(PetscOptionsSetValue(NULL, name.c_str(), value.empty() ? NULL : value.c_str()));
  }
  if (!home.empty() && !now.count("-output_dir") && !before.count("-output_dir")) PetscCall(PetscOptionsSetValue(NULL, "-output_dir", home.c_str()));
  PetscFunctionReturn(0);
}

} // namespace

void requestStop(int signal) { gStopSignal = signal; }

PetscErrorCode RunOptions::setFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  PetscBool stepsSet = PETSC_FALSE, timeSet = PETSC_FALSE;
  char fault[64] = "";  // the test hooks' (read again by faultPoint)
  PetscInt faultRank = 1, faultCount = 1;
  PetscBool faultRankSet = PETSC_FALSE;
  PetscReal faultWait = 10;
  PetscOptionsBegin(comm, NULL, "Time loop, summary and checkpoint options", NULL);
  PetscCall(LaminaOptionsInt("-max_steps", "Time steps after the first solve (with -max_time alone: unlimited)", NULL, run.maxSteps, &run.maxSteps, &stepsSet));
  PetscCall(LaminaOptionsReal("-max_time", "End time", NULL, run.maxTime, &run.maxTime, &timeSet));
  PetscCall(LaminaOptionsReal("-dt", "Fixed time step (0: Courant step)", NULL, dt, &dt, NULL));
  PetscCall(LaminaOptionsReal("-courant", "Fraction of an element a particle may travel per step", NULL, courant, &courant, NULL));
  PetscCall(LaminaOptionsInt("-time_order", "Order in time of the particle, director, tracer and wall advance: 1 (the step start's velocity) or 2 (explicit midpoint: a second solve at t + dt/2)",
                             NULL, timeOrder, &timeOrder, NULL));
  PetscCall(LaminaOptionsReal("-dt_max", "Largest time step", NULL, run.dtMax, &run.dtMax, NULL));
  PetscCall(LaminaOptionsReal("-max_shortening", "Shortening box: end the run at this shortening 1 - L/L0", NULL, run.maxShortening, &run.maxShortening, NULL));
  PetscCall(LaminaOptionsReal("-picard_rtol", "Corrector iterations stop when |du| / |u| falls below this", NULL, picardRtol, &picardRtol, NULL));
  PetscCall(LaminaOptionsInt("-picard_max_it", "Largest number of corrector iterations per step (0: predictor only)", NULL, picardMaxIt, &picardMaxIt, NULL));
  PetscCall(LaminaOptionsBool("-picard_monitor", "Print |du| / |u| of every corrector iteration", NULL, picardMonitor, &picardMonitor, NULL));
  PetscCall(LaminaOptionsString("-summary", "Write the JSON run summary to this file, new or one Lamina wrote (rewritten at every output step)", NULL, summary, summary, sizeof summary, NULL));
  PetscCall(LaminaOptionsInt("-checkpoint_every", "Write a checkpoint every N steps (0: off)", NULL, checkpointEvery, &checkpointEvery, NULL));
  PetscCall(LaminaOptionsReal("-checkpoint_wall", "Write a checkpoint every this many minutes of wall time (0: off)", NULL, checkpointWall, &checkpointWall, NULL));
  PetscCall(LaminaOptionsString("-restart", "Continue from this checkpoint (file, the directory holding checkpoint.h5, or the run's output directory)", NULL, restart, restart, sizeof restart, NULL));
  PetscCall(LaminaOptionsBool("-simulation_view", "Print every module's set-up before the first step", NULL, view, &view, NULL));
  {  // read where the sizes are checked (requireFeasibleSize); listed here for -help
    PetscBool memoryCheck = PETSC_TRUE;
    PetscCall(LaminaOptionsBool("-memory_check", "Refuse a run whose estimated memory exceeds what a node has free", NULL, memoryCheck, &memoryCheck, NULL));
  }
  PetscCall(LaminaOptionsBool("-allow_unused_options", "Warn about options nobody read instead of stopping", NULL, allowUnused, &allowUnused, NULL));
  // The test hooks: read again by faultPoint where the phase comes; listed here for -help.
  PetscCall(LaminaOptionsString("-fault_inject", "Test hook: raise an error on one rank at checkpoint_read, checkpoint_write, output, migration or solve", NULL, fault,
                                fault, sizeof fault, NULL));
  PetscCall(LaminaOptionsInt("-fault_rank", "Test hook: the rank -fault_inject fails", NULL, faultRank, &faultRank, &faultRankSet));
  PetscCall(LaminaOptionsInt("-fault_count", "Test hook: -fault_inject fails the N-th time its phase comes", NULL, faultCount, &faultCount, NULL));
  PetscCall(LaminaOptionsReal("-fault_agreement_seconds", "Test hook: how long the ranks wait for one that failed before the job ends", NULL, faultWait, &faultWait, NULL));
  PetscOptionsEnd();
  {
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(comm, &size));
    const std::string phases = " checkpoint_read checkpoint_write output migration solve ";
    PetscCheck(!fault[0] || phases.find(" " + std::string(fault) + " ") != std::string::npos, comm, kInputError,
               "option -fault_inject: '%s' is not a phase (checkpoint_read, checkpoint_write, output, migration, solve)", fault);
    PetscCheck(!faultRankSet || (faultRank >= -1 && faultRank < size), comm, kInputError, "option -fault_rank: %" PetscInt_FMT " is not a rank of this run (-1 .. %d)", faultRank, (int)size - 1);
    PetscCheck(faultCount >= 1, comm, kInputError, "option -fault_count: %" PetscInt_FMT " must be 1 or more", faultCount);
    PetscCheck(faultWait > 0 && faultWait <= 3600, comm, kInputError, "option -fault_agreement_seconds: %g must lie in (0, 3600]", (double)faultWait);
  }
  PetscCall(requireAtLeast(comm, "-max_steps", run.maxSteps, 0));
  if (timeSet && !stepsSet) run.maxSteps = PETSC_MAX_INT;  // the end time alone ends the run
  PetscCheck(dt >= 0 && !PetscIsInfOrNanReal(dt), comm, kInputError, "option -dt must be >= 0 and finite, got %g", (double)dt);
  PetscCheck(courant > 0 && courant <= 1, comm, kInputError, "option -courant must lie in (0, 1], got %g", (double)courant);
  PetscCheck(timeOrder == 1 || timeOrder == 2, comm, kInputError, "option -time_order must be 1 or 2, got %" PetscInt_FMT, timeOrder);
  PetscCall(requirePositive(comm, "-max_time", run.maxTime));
  PetscCall(requirePositive(comm, "-picard_rtol", picardRtol));
  PetscCall(requireAtLeast(comm, "-picard_max_it", picardMaxIt, 0));
  PetscCall(requirePositive(comm, "-dt_max", run.dtMax));
  PetscCall(requireAtLeast(comm, "-checkpoint_every", checkpointEvery, 0));
  PetscCheck(checkpointWall >= 0 && !PetscIsInfOrNanReal(checkpointWall), comm, kInputError,
             "option -checkpoint_wall must be >= 0 and finite, got %g", (double)checkpointWall);
  {  // a positive value that underflowed to 0 would silently switch checkpoints off
    char text[64] = "";
    PetscBool given;
    PetscCall(PetscOptionsGetString(NULL, NULL, "-checkpoint_wall", text, sizeof text, &given));
    const bool zeroWritten = !given || std::strspn(text, "0.+-eE") == std::strlen(text);
    PetscCheck(checkpointWall > 0 || zeroWritten, comm, kInputError, "option -checkpoint_wall: '%s' is below the smallest positive number (0 switches checkpoints off)", text);
    PetscCheck(checkpointWall == 0 || 60 * checkpointWall >= 1e-3, comm, kInputError,
               "option -checkpoint_wall: %g minutes is shorter than a millisecond (0 switches checkpoints off)", (double)checkpointWall);
  }
  if (run.closingVelocity > 0)
    PetscCheck(run.maxShortening > 0 && run.maxShortening < 0.9, comm, kInputError, "option -max_shortening must lie in (0, 0.9), got %g",
               (double)run.maxShortening);
  PetscFunctionReturn(0);
}

Simulation::~Simulation() {
  SNESDestroy(&snes_);
  MatDestroy(&jacobian_);
  VecDestroy(&snesResidual_);
  VecDestroy(&assembledAt_);
  VecDestroy(&prescribed_);
  VecDestroy(&previous_);
  VecDestroy(&velocityLocal_);
}

PetscErrorCode Simulation::setFromOptions(MPI_Comm comm) {
  PetscFunctionBeginUser;
  comm_ = comm;
  wallStart_ = lastCheckpointWall_ = MPI_Wtime();
  PetscCall(PetscLogStageRegister("Setup", &stageSetup_));
  PetscCall(PetscLogStageRegister("Assembly", &stageAssembly_));
  PetscCall(PetscLogStageRegister("Solve", &stageSolve_));
  PetscCall(PetscLogStageRegister("Particles", &stageParticles_));
  PetscCall(PetscLogStageRegister("Output", &stageOutput_));
  PetscCall(PetscLogStageRegister("Checkpoint", &stageCheckpoint_));
  setupTime_.begin();
  PetscCall(PetscLogStagePush(stageSetup_));
  char restart[PETSC_MAX_PATH_LEN] = "";
  PetscCall(PetscOptionsGetString(NULL, NULL, "-restart", restart, sizeof restart, NULL));
  if (restart[0]) PetscCall(inheritCheckpointOptions(comm, checkpointFile(restart)));

  PetscBool help, list = PETSC_FALSE;
  PetscCall(PetscOptionsHasHelp(NULL, &help));
  help_ = help;
  char sceneName[64] = "solcx";
  const std::string available = SceneRegistry::instance().list();
  PetscOptionsBegin(comm, NULL, "Lamina run options", NULL);
  PetscCall(LaminaOptionsString("-scene", ("Scene: " + available).c_str(), NULL, sceneName, sceneName, sizeof sceneName, NULL));
  PetscCall(LaminaOptionsBool("-list_options", "Print every option (name, type, values) and exit", NULL, list, &list, NULL));
  PetscOptionsEnd();
  listOptions_ = list;
  scene_ = SceneRegistry::instance().create(sceneName);
  PetscCheck(scene_, comm, kInputError, "option -scene: unknown scene '%s' (available: %s)", sceneName, available.c_str());
  if (help || list) {  // every scene's options, not just the selected one's
    for (const auto &e : SceneRegistry::instance().entries())
      if (e.first != sceneName) PetscCall(e.second.second()->setFromOptions(comm));
  }
  {  // the dimension first: a scene's options and defaults may depend on it (the mesh options
     // read -mz again and check it)
    PetscInt mz = 0;
    PetscOptionsBegin(comm, NULL, "Lamina run dimension", NULL);
    PetscCall(LaminaOptionsInt("-mz", "Elements in z (0: a 2-D run)", NULL, mz, &mz, NULL));
    PetscOptionsEnd();
    dim_ = mz > 0 ? 3 : 2;
    PetscCall(scene_->setDimension(comm, dim_));
  }
  PetscCall(scene_->setFromOptions(comm));
  needs_ = scene_->needs();
  PetscCall(collectLawNeeds(false));
  const SceneDefaults defaults = scene_->defaults();
  meshOptions_.box = defaults.box;
  meshOptions_.periodicX = defaults.periodicX ? PETSC_TRUE : PETSC_FALSE;
  PetscCall(meshOptions_.setFromOptions(comm));
  options_.run = defaults;
  PetscCall(options_.setFromOptions(comm));
  PetscCall(model_.setFromOptions(comm, defaults.dtElastic, laws_.elastic));
  PetscCall(collectLawNeeds(model_.coupling() == CorotationCoupling::Monolithic));
  // The Maxwell update carries the stress over whole steps (first order in dt_e): a midpoint
  // solve would need a half-step history it does not have.
  PetscCheck(options_.timeOrder == 1 || !laws_.elastic, comm, kInputError,
             "option -time_order 2: visco-elastic scenes advance at first order (the Maxwell update is first order in -dt_elastic)");
  PetscCall(quadratureOptions_.setFromOptions(comm));
  particleOptions_.minimum = defaults.particlesMin;
  PetscCall(particleOptions_.setFromOptions(comm));
  PetscCall(stokesOptions_.setFromOptions(comm));
  PetscCall(outputOptions_.setFromOptions(comm));
  particles_ = needs_.particles || quadratureOptions_.kind == QuadratureKind::Particles;
  if (dim_ == 3) PetscCall(requireSupported3d());
  PetscCall(PetscLogStagePop());
  setupTime_.end();
  PetscFunctionReturn(0);
}

PetscErrorCode Simulation::requireSupported3d() const {
  PetscFunctionBeginUser;
  for (PetscInt k = 0; k < scene_->materialCount(); ++k) PetscCall(MaterialModel::refuse3d(comm_, k, scene_->material(k)));
  PetscCheck(!laws_.elastic || model_.coupling() == CorotationCoupling::FixedPoint, comm_, kInputError,
             "option -corotation_coupling monolithic: the linearised corotation is 2-D only; 3-D visco-elastic runs take fixed_point");
  PetscCheck(!particles_ || quadratureOptions_.property != GaussProperty::Laminate, comm_, kInputError,
             "option -gauss_property laminate: the laminate average is 2-D only (its layer-shear projector); use average or nearest with -mz");
  PetscFunctionReturn(0);
}

// What the laws of the scene's materials need of the run (constitutive.hpp). A material whose
// law does not match its parameters was changed after composeLaw: a scene defect, caught here.
PetscErrorCode Simulation::collectLawNeeds(bool monolithicCorotation) {
  PetscFunctionBeginUser;
  laws_ = LawNeeds{};
  laws_.monolithicCorotation = monolithicCorotation;
  laws_.voigt = dim_ == 3 ? 6 : 3;
  for (PetscInt k = 0; k < scene_->materialCount(); ++k) {
    const Material &m = scene_->material(k);
    MaterialLaw fresh;
    PetscCheck(LawRegistry::instance().select(m, fresh) && fresh == m.law, comm_, PETSC_ERR_PLIB,
               "scene %s: material %" PetscInt_FMT " (%s) was changed after its law was composed (composeLaw)", scene_->name(), k, m.name.c_str());
    m.law.addNeeds(m, laws_);
  }
  PetscFunctionReturn(0);
}

namespace {
// Bytes of memory a node has free (MemAvailable), 0 when unknown.
double availableMemory() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kb;
  while (in >> key >> kb) {
    if (key == "MemAvailable:") return kb * 1024;
    in.ignore(256, '\n');
  }
  return 0;
}
} // namespace

// Sizes are checked before anything is allocated: index overflow of this PETSc build (32-bit
// PetscInt) and an estimate of the memory against what each node has free. The estimate is
// fitted to the peak resident size of Q1-P0 runs (fold 128 x 64 to 512 x 256, Fig. 6b
// 256 x 128: 4.8-5.6 kB per element with two velocity dofs per node, about twice that with the
// rotation dof; the particles' fields) and rounded up; -memory_check false skips it.
PetscErrorCode Simulation::requireFeasibleSize(const FieldLayout &layout) const {
  PetscFunctionBeginUser;
  const double order = element_->order(), mx = meshOptions_.mx, my = meshOptions_.my, mz = dim_ == 3 ? meshOptions_.mz : 1, cells = mx * my * mz;
  const double unknowns = (mx * order + 1) * (my * order + 1) * (dim_ == 3 ? mz * order + 1 : 1) * layout.nodalDofs() + cells * layout.cellDofs();
  const double p = particleOptions_.layout.perCellDim, perCell = particles_ ? std::max(dim_ == 3 ? p * p * p : p * p, (double)particleOptions_.minimum) : 0;
  const double particles = cells * perCell, limit = (double)PETSC_MAX_INT;
  PetscCheck(unknowns < limit, comm_, kInputError,
             "options -mx/-my: %.3g unknowns exceed this PETSc's %d-bit indices (at most %.3g); use fewer elements, or PETSc built --with-64-bit-indices",
             unknowns, (int)(8 * sizeof(PetscInt)), limit);
  PetscCheck(particles < limit, comm_, kInputError,
             "options -mx/-my/-particles_per_cell_dim/-particles_min: %.3g particles exceed this PETSc's %d-bit indices (at most %.3g)", particles,
             (int)(8 * sizeof(PetscInt)), limit);
  MPI_Comm node;
  PetscCallMPI(MPI_Comm_split_type(comm_, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &node));
  PetscMPIInt size, onNode, nodeRank;
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  PetscCallMPI(MPI_Comm_size(node, &onNode));
  PetscCallMPI(MPI_Comm_rank(node, &nodeRank));
  // Bytes per element: 2-D Q1-P0 as fitted above. Other elements by the matrix entries an
  // element brings (its p^dim nodes' rows, each coupling (2p+1)^dim nodes and 2^dim cells, and
  // its cell rows) times bytes per entry fitted to peak sizes and rounded up by about 1.5:
  // 3-D Q1-P0 55 B/entry measured (mms 32^3), Q2-P1 36 (2-D 64^2) and 23 (3-D 16^3) (the
  // denser rows carry less per entry); doc/performance.md, "Memory estimate".
  const double dofs = layout.nodalDofs(), nc = layout.cellDofs(), corners = dim_ == 3 ? 8 : 4;
  const double nodeRows = std::pow(order, dim_) * dofs, stencil = std::pow(2 * order + 1, dim_), elementNodes = std::pow(order + 1, dim_);
  const double entries = nodeRows * (stencil * dofs + corners * nc) + nc * (elementNodes * dofs + nc);
  const double perElement = dim_ == 2 && order == 1 ? 6e3 * std::pow(dofs / 2.0, 2) : entries * (order == 1 ? 80.0 : dim_ == 2 ? 55.0 : 35.0);
  const double perRank = 60e6 + (perElement * cells + 200.0 * particles) / size;
  memoryEstimate_ = perRank;
  PetscBool check = PETSC_TRUE;
  PetscCall(PetscOptionsGetBool(NULL, NULL, "-memory_check", &check, NULL));
  if (!check) {
    PetscCallMPI(MPI_Comm_free(&node));
    PetscFunctionReturn(0);
  }
  double need[3] = {onNode * perRank, nodeRank == 0 ? availableMemory() : 0, (double)onNode}, worst[3];
  PetscCallMPI(MPI_Bcast(&need[1], 1, MPI_DOUBLE, 0, node));
  PetscCallMPI(MPI_Comm_free(&node));
  // The node that lacks most: its need and what it has.
  const double shortfall = need[1] > 0 ? need[0] / need[1] : 0;
  struct {
    double value;
    int rank;
  } mine = {shortfall, 0}, most;
  PetscCallMPI(MPI_Comm_rank(comm_, &mine.rank));
  PetscCallMPI(MPI_Allreduce(&mine, &most, 1, MPI_DOUBLE_INT, MPI_MAXLOC, comm_));
  std::copy(need, need + 3, worst);
  PetscCallMPI(MPI_Bcast(worst, 3, MPI_DOUBLE, most.rank, comm_));
  PetscCheck(most.value <= 1, comm_, kInputError,
             "options -mx/-my/-particles_per_cell_dim/-particles_min: the run needs about %.3g GB on a node (%d ranks there), which has %.3g GB free; use more nodes, "
             "fewer elements or particles (-memory_check false skips this estimate)",
             worst[0] / 1e9, (int)worst[2], worst[1] / 1e9);
  PetscFunctionReturn(0);
}

PetscErrorCode Simulation::setUp() {
  PetscFunctionBeginUser;
  if (listOptions_) {  // the registry, for the fuzz test and for scripts
    for (const auto &e : SceneRegistry::instance().entries()) PetscCall(PetscPrintf(comm_, "scene %s\n", e.first.c_str()));
    for (const OptionInfo &o : registeredOptions()) {
      std::string choices;
      for (const std::string &c : o.choices) choices += " " + c;
      PetscCall(PetscPrintf(comm_, "%s %s%s\n", o.name.c_str(), o.type.c_str(), choices.c_str()));
    }
    PetscFunctionReturn(0);
  }
  setupTime_.begin();
  PetscCall(PetscLogStagePush(stageSetup_));
  {  // the options as given (and inherited), before the solver set-up enters its split defaults:
     // a restart that changes the solver must not inherit the old solver's defaults
    char *all;
    PetscCall(PetscOptionsGetAll(NULL, &all));
    givenOptions_ = all;
    PetscCall(PetscFree(all));
  }
  element_ = createElementType(meshOptions_.element);
  PetscCheck(element_, comm_, kInputError, "option -element: unknown element type '%s' (available: q1p0, q2p1)", meshOptions_.element);
  if (dim_ == 3) element3_ = createElementType<3>(meshOptions_.element);
  // The rotation dof exists only when the scene has couple stresses.
  const bool multiplier = laws_.cosserat && stokesOptions_.multiplier();
  // Q2-P1 ties the spin only through the mixed form's P1 multiplier: a plain penalty at its
  // Gauss points locks (the penalty acts on the full quadratic spin, not its P1 projection).
  PetscCheck(element_->order() == 1 || !laws_.cosserat || multiplier, comm_, kInputError,
             "option %s: -element %s ties the spin through its P1 multiplier (-cosserat_penalty_quadrature one_point -cosserat_penalty_form mixed, the defaults)",
             stokesOptions_.penaltyQuadrature == PenaltyQuadrature::Full ? "-cosserat_penalty_quadrature full" : "-cosserat_penalty_form penalty", meshOptions_.element);
  // A carried or exact spin constraint lives on the mixed form's multiplier (in the pressure space).
  // The carried bending moment varies inside a Q2 element (the curvature is linear there): the
  // element average of the particles' moments drops that, and the Maxwell bending check is then
  // 18% off (tests/mpi/q2p1.py); at the particles themselves it holds to 1e-4.
  PetscCheck(element_->order() == 1 || !(laws_.cosserat && laws_.elastic) || quadratureOptions_.kind == QuadratureKind::Particles, comm_, kInputError,
             "option -quadrature gauss: an elastic couple-stress material with -element %s needs -quadrature particles (its bending history varies inside the element)",
             meshOptions_.element);
  const char *constraintKind = laws_.exactSpinConstraint ? "exact" : "Maxwell (an elastic couple-stress material's default)";
  PetscCheck(!(laws_.spinHistory || laws_.exactSpinConstraint) || stokesOptions_.penaltyQuadrature == PenaltyQuadrature::OnePoint, comm_,
             kInputError, "option -cosserat_penalty_quadrature full: the %s spin constraint needs one_point (the multiplier in the pressure space); or -mat_<k>_spin_constraint viscous",
             constraintKind);
  PetscCheck(!(laws_.spinHistory || laws_.exactSpinConstraint) || multiplier, comm_, kInputError,
             "option -cosserat_penalty_form penalty: the %s spin constraint needs the mixed form (its multiplier); or -mat_<k>_spin_constraint viscous", constraintKind);
  FieldLayout layout;
  layout.dim = dim_;
  layout.rotation = laws_.cosserat;
  layout.multiplier = multiplier;
  layout.pressureDofs = element_->pressureDofsPerElement();
  if (!help_) PetscCall(requireFeasibleSize(layout));
  {  // the vertical axis: y in 2-D, z in 3-D
    const Box &b = meshOptions_.box;
    const bool flat = dim_ == 2;
    PetscCall(scene_->elementLinesVertical(comm_, flat ? meshOptions_.my : meshOptions_.mz, flat ? b.y0 : b.z0, flat ? b.y1 : b.z1, &meshOptions_.grading.linesVertical));
    PetscCheck(meshOptions_.grading.linesVertical.empty() || (flat ? meshOptions_.grading.ratioY : meshOptions_.grading.ratioZ) == 1, comm_, kInputError,
               "option %s: scene %s fits its vertical lines to its layers (its layer-elements option); use one or the other", flat ? "-grid_ratio_y" : "-grid_ratio_z",
               scene_->name());
  }
  if (dim_ == 3) {
    const PetscInt m[3] = {meshOptions_.mx, meshOptions_.my, meshOptions_.mz};
    PetscCall(mesh_.create(comm_, *element3_, m, meshOptions_.box, layout, meshOptions_.grading));
  } else {
    PetscCall(mesh_.create(comm_, *element_, meshOptions_.mx, meshOptions_.my, meshOptions_.box, layout, meshOptions_.periodicX, meshOptions_.grading));
  }
  PetscCall(scene_->shapeMesh(mesh_));
  PetscCall(followLayers());
  PetscCheck(!(particles_ && mesh_.deformed()), comm_, kInputError,
             "option -quadrature particles: scene %s deforms its mesh, and particles need a tensor-product mesh", scene_->name());
  PetscCheck(options_.run.closingVelocity <= 0 || !meshOptions_.periodicX, comm_, kInputError, "option -periodic_x: a shortening box needs side walls");
  length0_ = meshOptions_.box.x1 - meshOptions_.box.x0;
  if (help_) {  // the Stokes solver lists its PETSc options (nested ones at KSPSetUp); no solve, no files
    if (needs_.stokes) {
      PetscCall(stokes_.setup(mesh_, scene_->boundaryConditions(), needs_.compressible));
      const Scene &scene = *scene_;
      const MaterialModel &model = model_;
      if (dim_ == 3) PetscCall(assemble());  // (no particles in 3-D)
      else PetscCall(stokes_.assemble(FunctionQuadrature(mesh_, [&scene, &model, scratch = Material{}](const MaterialPoint &p, Coefficient &c) mutable { sceneCoefficient(scene, model, p, c, scratch); })));
      PetscCall(KSPSetUp(stokes_.ksp()));
    }
    PetscCall(PetscLogStagePop());
    setupTime_.end();
    PetscFunctionReturn(0);
  }
  if (needs_.stokes) {
    stokes_.setPenaltyQuadrature(stokesOptions_.penaltyQuadrature);
    stokes_.setLinearisedCorotation(laws_.elastic && model_.coupling() == CorotationCoupling::Monolithic);
    // Particles as quadrature points put the element-scale jumps of a particle-carried density
    // into the right-hand side, where the mass-matrix Schur stalls (Rayleigh-Taylor): LSC. Without
    // a body force (the folds) LSC does not converge and the mass matrix does (doc/performance.md).
    const bool lsc = quadratureOptions_.kind == QuadratureKind::Particles && needs_.buoyancy;
    stokes_.setSchurPreDefault(lsc ? SchurPre::Lsc : SchurPre::Mass);
    PetscCall(stokes_.setup(mesh_, scene_->boundaryConditions(), needs_.compressible));
    double v[3], pressure;
    if (scene_->backgroundFlow(mesh_.nodeCoordinates(0), v, &pressure)) {
      Vec background;
      PetscCall(DMCreateGlobalVector(mesh_.pack(), &background));
      PetscCall(fillBackgroundFlow(mesh_, *scene_, background));
      PetscCall(stokes_.setInitialGuess(background));
      PetscCall(VecDestroy(&background));
    }
    if (laws_.nonlinear) PetscCall(createNonlinearSolver());
  } else {
    PetscCall(DMCreateGlobalVector(mesh_.pack(), &prescribed_));
  }
  const bool restart = options_.restart[0] != 0;
  if (particles_) {
    // The scene's fields, then those its materials' laws carry (stress history only where a
    // material is visco-elastic, the couple and spin stresses where one carries them).
    std::vector<ParticleField> fields = needs_.particleFields;
    fields.insert(fields.end(), laws_.fields.begin(), laws_.fields.end());
    if (options_.timeOrder == 2) {  // the step's start, for the midpoint rule's corrector
      fields.push_back({Particles::kStartPosition, dim_, PETSC_REAL});
      for (const ParticleField &f : needs_.particleFields)
        if (f.name == Particles::kDirector) fields.push_back({Particles::kStartDirector, dim_, PETSC_REAL});
    }
    PetscCall(swarm_.create(mesh_, fields));
    swarm_.setDirectorFrozen(particleOptions_.directorFixed);
    if (!restart) {  // a restart reads the points from the checkpoint
      PetscCall(swarm_.populate(particleOptions_.layout));
      PetscCall(scene_->initialiseParticles(swarm_));
      PetscCall(swarm_.checkFinite(0));
    }
  }
  if (laws_.elastic) PetscCall(DMCreateGlobalVector(mesh_.pack(), &previous_));
  gridScale_.setUp(particles_ && needs_.layered);
  // The elastic load monitor's layer-parallel compression is the 2-D one (a 3-D layer's in-plane
  // stress is a 2 x 2 tensor: a follow-up); a 3-D run reports no load ratio.
  elasticLoad_.setUp(particles_ && needs_.layered && laws_.elastic && dim_ == 2, model_.stressRate() == StressRate::Jaumann);
  PetscCall(DMCreateLocalVector(mesh_.nodal(), &velocityLocal_));
  PetscCall(output_.setup(comm_, outputOptions_.directory, scene_->name()));  // (stores the names only: nothing is made before commit)
  PetscCall(newRunId(comm_, &runId_));
  if (restart) PetscCall(readCheckpoint());  // its id replaces the new one
  PetscCall(preflight());
  PetscCall(PetscLogStagePop());
  setupTime_.end();
  if (options_.view) PetscCall(view(PETSC_VIEWER_STDOUT_(comm_)));
  // Every option but the solver's must have been read by now (those of nested solvers are read
  // in the first solve, and checked after it).
  PetscCall(checkUnusedOptions(comm_, false, options_.allowUnused));
  PetscFunctionReturn(0);
}

PetscErrorCode Simulation::view(PetscViewer viewer) const {
  PetscFunctionBeginUser;
  PetscCall(PetscViewerASCIIPrintf(viewer, "scene: %s\n", scene_->name()));
  PetscCall(mesh_.view(viewer));
  PetscCall(model_.view(viewer));
  if (particles_) PetscCall(swarm_.view(viewer));
  if (outputOptions_.every > 0) PetscCall(output_.view(viewer));
  if (needs_.stokes) PetscCall(stokes_.view(viewer));
  PetscFunctionReturn(0);
}

SceneState Simulation::sceneState(const PetscScalar *velocityLocal) const {
  return SceneState{mesh_, needs_.stokes ? &stokes_ : nullptr, particles_ ? &swarm_ : nullptr, t_.step, t_.time, velocityLocal,
                    t_.shortening, gridScale_.roughness().empty() ? 0.0 : gridScale_.roughness().back(), &model_,
                    elasticLoad_.loadRatio().empty() ? 0.0 : elasticLoad_.loadRatio().back()};
}

PetscErrorCode Simulation::updateVelocityLocal(Vec state) {
  PetscFunctionBeginUser;
  Vec u, p;
  PetscCall(DMCompositeGetAccess(mesh_.pack(), state, &u, &p));
  PetscCall(DMGlobalToLocal(mesh_.nodal(), u, INSERT_VALUES, velocityLocal_));
  PetscCall(DMCompositeRestoreAccess(mesh_.pack(), state, &u, &p));
  PetscFunctionReturn(0);
}

PetscErrorCode Simulation::assemble() {
  PetscFunctionBeginUser;
  assemblyTime_.begin();
  PetscCall(PetscLogStagePush(stageAssembly_));
  if (dim_ == 3) PetscCall(withQuadrature<3>(false, [this](const QuadratureSourceT<3> &q) { return stokes_.assemble(q); }));
  else PetscCall(withQuadrature<2>(false, [this](const QuadratureSource &q) { return stokes_.assemble(q); }));
  PetscCall(PetscLogStagePop());
  assemblyTime_.end();
  PetscFunctionReturn(0);
}

template <int dim> PetscErrorCode Simulation::withQuadrature(bool tangent, const std::function<PetscErrorCode(const QuadratureSourceT<dim> &)> &body) {
  PetscFunctionBeginUser;
  const Scene &scene = *scene_;
  const MaterialModel &model = model_;
  Material scratch;
  CoefficientFunctionT<dim> coefficient = [&scene, &model, &scratch, tangent](const MaterialPointT<dim> &p, CoefficientT<dim> &c) {
    if (!tangent) return sceneCoefficient(scene, model, p, c, scratch);
    MaterialPointT<dim> q = p;
    q.tangent = true;
    sceneCoefficient(scene, model, q, c, scratch);
  };
  const PetscScalar *vl = nullptr;  // a power law's iterate: its strain rate at the points
  if (strainRates_) PetscCall(VecGetArrayRead(velocityLocal_, &vl));
  if (particles_) PetscCall(body(ParticleQuadratureT<dim>(swarm_, coefficient, quadratureOptions_, vl, !scene.pointInputReadsPosition())));
  else PetscCall(body(FunctionQuadratureT<dim>(mesh_, coefficient, vl)));
  if (vl) PetscCall(VecRestoreArrayRead(velocityLocal_, &vl));
  PetscFunctionReturn(0);
}
template PetscErrorCode Simulation::withQuadrature<2>(bool, const std::function<PetscErrorCode(const QuadratureSource &)> &);
template PetscErrorCode Simulation::withQuadrature<3>(bool, const std::function<PetscErrorCode(const QuadratureSourceT<3> &)> &);

// Assembles and solves once; a failed or inaccurate solve stops with the reason (the output
// keeps the last good step; the series and a "failed" summary follow in recordFailure).
PetscErrorCode Simulation::solveOnce(PetscInt *iterations, PetscReal *residual) {
  PetscFunctionBeginUser;
  PetscCheck(!particles_ || swarm_.weights().minPerElement > 0, comm_, kInputError,
             "step %" PetscInt_FMT ": an element holds no particle; raise -particles_min or -particles_per_cell_dim", t_.step);
  PetscCall(faultPoint(comm_, "solve"));
  if (laws_.nonlinear) PetscFunctionReturn(solveNonlinear(iterations, residual));
  PetscCall(assemble());
  solveTime_.begin();
  PetscCall(PetscLogStagePush(stageSolve_));
  SolveReport report;
  PetscCall(stokes_.solve(&report));
  PetscCall(PetscLogStagePop());
  solveTime_.end();
  *iterations = report.iterations;
  *residual = report.residual;
  if (report.tolerance >= 1) {  // a tolerance no smaller than |b|: the solve may stop before it starts
    PetscReal rtol, atol, dtol;
    PetscInt maxIt;
    PetscCall(KSPGetTolerances(stokes_.ksp(), &rtol, &atol, &dtol, &maxIt));
    PetscCheck(rtol < 1, comm_, kInputError, "option -stokes_ksp_rtol %g: must lie below 1 (a relative tolerance of 1 or more accepts the initial guess)", (double)rtol);
    SETERRQ(comm_, kInputError, "option -stokes_ksp_atol %g: not below the right-hand side's norm, so \"converged\" would mean nothing; lower it", (double)atol);
  }
  if (report.reason <= 0 || !report.accurate()) {  // the series and a "failed" summary follow (recordFailure)
    PetscCheck(report.finite, comm_, PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT ": the Stokes solution holds NaN or Inf (%s after %" PetscInt_FMT " iterations)",
               t_.step, KSPConvergedReasons[report.reason], report.iterations);
    PetscCheck(report.reason > 0, comm_, PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT ": Stokes solve did not converge: %s after %" PetscInt_FMT " iterations (residual %g)",
               t_.step, KSPConvergedReasons[report.reason], report.iterations, (double)report.residual);
    SETERRQ(comm_, PETSC_ERR_NOT_CONVERGED,
            "step %" PetscInt_FMT ": Stokes solve inaccurate: true residual |b - Ax|/|b| = %.3g exceeds 10 x the tolerance %.3g (the KSP reported %s after %" PetscInt_FMT
            " iterations; a preonly or richardson KSP needs an exact preconditioner, else this system cannot reach it: loosen -stokes_ksp_rtol)",
            t_.step, (double)report.trueResidual, (double)report.tolerance, KSPConvergedReasons[report.reason], report.iterations);
  }
  PetscFunctionReturn(0);
}

// Power law: F(u) = A(u) u - b with A assembled at the strain rate of u (the Picard operator).
// From a zero iterate (the first step) the points take their reference viscosities.
PetscErrorCode Simulation::formFunction(SNES, Vec x, Vec f, void *ctx) {
  Simulation &sim = *static_cast<Simulation *>(ctx);
  PetscReal norm;
  PetscFunctionBeginUser;
  PetscCall(VecNorm(x, NORM_INFINITY, &norm));
  PetscCall(sim.updateVelocityLocal(x));
  sim.strainRates_ = norm > 0;
  PetscCall(sim.assemble());
  if (!sim.assembledAt_) PetscCall(VecDuplicate(x, &sim.assembledAt_));
  PetscCall(VecCopy(x, sim.assembledAt_));
  PetscCall(MatMult(sim.stokes_.matrix(), x, f));
  PetscCall(VecAXPY(f, -1.0, sim.stokes_.rhs()));
  PetscFunctionReturn(0);
}

// P is the Picard operator A(u), assembled by the last residual at the same u (SNES evaluates F
// there first). J: A(u) itself (Picard), Newton's consistent tangent dF/du
// (-nonlinear_jacobian newton), or -snes_mf_operator's finite-difference action.
PetscErrorCode Simulation::formJacobian(SNES snes, Vec x, Mat J, Mat P, void *ctx) {
  Simulation &sim = *static_cast<Simulation *>(ctx);
  PetscBool same;
  PetscFunctionBeginUser;
  PetscCall(VecEqual(x, sim.assembledAt_, &same));
  if (!same) {
    Vec f;
    PetscCall(VecDuplicate(x, &f));
    PetscCall(formFunction(snes, x, f, ctx));
    PetscCall(VecDestroy(&f));
  }
  if (J == sim.jacobian_) {
    sim.assemblyTime_.begin();
    PetscCall(PetscLogStagePush(sim.stageAssembly_));
    if (sim.dim_ == 3) PetscCall(sim.withQuadrature<3>(true, [&sim, J](const QuadratureSourceT<3> &q) { return sim.stokes_.assembleJacobian(q, J); }));
    else PetscCall(sim.withQuadrature<2>(true, [&sim, J](const QuadratureSource &q) { return sim.stokes_.assembleJacobian(q, J); }));
    PetscCall(PetscLogStagePop());
    sim.assemblyTime_.end();
  } else if (J != P) {  // -snes_mf_operator: the matrix-free Jacobian takes x as its base here
    PetscCall(MatAssemblyBegin(J, MAT_FINAL_ASSEMBLY));
    PetscCall(MatAssemblyEnd(J, MAT_FINAL_ASSEMBLY));
  }
  PetscFunctionReturn(0);
}

// SNES around the Stokes KSP, reading -snes_* (so they count as used before the first step):
// newtonls with a full step and the Picard operator as Jacobian is Picard iteration; with
// -nonlinear_jacobian newton, after the Picard phase, the Jacobian is the consistent tangent
// (preconditioned by the Picard operator, which is symmetric and suits the AMG) with a
// backtracking line search (or -snes_linesearch_type); converged when |F| falls by -snes_rtol
// (default 1e-6) or the update by -snes_stol (1e-10); up to 5 linear solves may stop at their
// iteration limit (-snes_max_linear_solve_fail).
PetscErrorCode Simulation::createNonlinearSolver() {
  PetscFunctionBeginUser;
  const char *jacobians[] = {"picard", "newton"};
  PetscInt jacobian = 0;
  PetscOptionsBegin(comm_, NULL, "Nonlinear (power-law) solve options", NULL);
  PetscCall(LaminaOptionsEList("-nonlinear_jacobian", "Jacobian of the power-law solve: the Picard operator A(u) or Newton's consistent tangent", NULL, jacobians, 2,
                               jacobians[jacobian], &jacobian, NULL));
  PetscCall(LaminaOptionsReal("-nonlinear_newton_switch", "Newton: Picard steps until |F| < switch |F_0|, then the tangent (0: Picard throughout, 1: Newton from the start)", NULL,
                               newtonSwitch_, &newtonSwitch_, NULL));
  PetscOptionsEnd();
  PetscCheck(newtonSwitch_ >= 0 && newtonSwitch_ <= 1, comm_, kInputError, "option -nonlinear_newton_switch must lie in [0, 1], got %g", (double)newtonSwitch_);
  SNESLineSearch ls;
  PetscCall(SNESCreate(comm_, &snes_));
  PetscCall(SNESSetKSP(snes_, stokes_.ksp()));
  PetscCall(VecDuplicate(stokes_.solution(), &snesResidual_));
  PetscCall(SNESSetFunction(snes_, snesResidual_, formFunction, this));
  newton_ = jacobian == 1;  // its matrix is made once A is assembled (solveNonlinear)
  PetscCall(SNESSetJacobian(snes_, stokes_.matrix(), stokes_.matrix(), formJacobian, this));
  PetscCall(SNESSetType(snes_, SNESNEWTONLS));
  PetscCall(SNESGetLineSearch(snes_, &ls));
  PetscCall(SNESLineSearchSetType(ls, SNESLINESEARCHBASIC));
  PetscCall(SNESSetTolerances(snes_, 1e-50, 1e-6, 1e-10, 100, -1));
  // A linear solve that stops at its iteration limit still gives a descent step: near the root a
  // matrix-free Newton (-snes_mf_operator) cannot reach the KSP tolerance relative to a tiny |F|.
  PetscCall(SNESSetMaxLinearSolveFailures(snes_, 5));
  PetscCall(SNESSetConvergenceHistory(snes_, NULL, NULL, PETSC_DECIDE, PETSC_TRUE));  // F_0 of each solve
  PetscCall(SNESSetFromOptions(snes_));
  {  // a nonlinear law needs iterations: one linear solve would be reported as converged
    SNESType type;
    PetscCall(SNESGetType(snes_, &type));
    PetscBool once;
    PetscCall(PetscStrbeginswith(type, "ksp", &once));  // ksponly, ksptransposeonly
    PetscCheck(!once, comm_, kInputError, "option -snes_type %s: a nonlinear (power-law) run needs an iterated solve (newtonls, the default)", type);
  }
  Mat J;
  PetscCall(SNESGetJacobian(snes_, &J, NULL, NULL, NULL));
  newton_ = newton_ && J == stokes_.matrix();  // -snes_mf_operator brings its own Jacobian: one phase
  PetscBool userLineSearch;
  SNESLineSearchType type;
  PetscCall(PetscOptionsHasName(NULL, NULL, "-snes_linesearch_type", &userLineSearch));
  PetscCall(SNESLineSearchGetType(ls, &type));
  newtonLineSearch_ = userLineSearch ? type : SNESLINESEARCHBT;
  PetscFunctionReturn(0);
}

// One SNES solve from x to |F| <= max(atol, rtol |F_0|) (F_0: this phase's start): with the
// tangent and the Newton line search, or with the Picard operator and a full step.
PetscErrorCode Simulation::nonlinearPhase(bool tangent, PetscReal atol, PetscReal rtol, NonlinearProgress *progress) {
  PetscFunctionBeginUser;
  if (newton_) {
    SNESLineSearch ls;
    PetscCall(SNESSetJacobian(snes_, tangent ? jacobian_ : stokes_.matrix(), stokes_.matrix(), formJacobian, this));
    PetscCall(SNESGetLineSearch(snes_, &ls));
    PetscCall(SNESLineSearchSetType(ls, tangent ? newtonLineSearch_.c_str() : SNESLINESEARCHBASIC));
  }
  PetscReal a, r, stol;
  PetscInt maxIt, maxF, its, linear;
  PetscCall(SNESGetTolerances(snes_, &a, &r, &stol, &maxIt, &maxF));
  PetscCall(SNESSetTolerances(snes_, atol, rtol, stol, maxIt, maxF));
  PetscCall(SNESSolve(snes_, NULL, stokes_.solution()));
  PetscCall(SNESSetTolerances(snes_, a, r, stol, maxIt, maxF));
  PetscCall(SNESGetConvergedReason(snes_, &progress->reason));
  PetscCall(SNESGetIterationNumber(snes_, &its));
  PetscCall(SNESGetLinearSolveIterations(snes_, &linear));
  PetscCall(SNESGetFunctionNorm(snes_, &progress->norm));
  PetscReal *history;
  PetscInt n;
  PetscCall(SNESGetConvergenceHistory(snes_, &history, NULL, &n));
  if (progress->iterations == 0 && n > 0) progress->initialNorm = history[0];
  progress->iterations += its, progress->linear += linear;
  PetscFunctionReturn(0);
}

// The nonlinear solve of a power-law step: SNES around the Stokes KSP (-snes_* options; the
// default newtonls with the Picard operator as Jacobian and a full step is Picard iteration).
PetscErrorCode Simulation::solveNonlinear(PetscInt *iterations, PetscReal *residual) {
  PetscFunctionBeginUser;
  Vec x = stokes_.solution();
  PetscReal norm;
  PetscCall(VecNorm(x, NORM_INFINITY, &norm));
  PetscInt startIts = 0;
  if (norm == 0) {
    // From rest: one linear solve with the reference viscosities first. The law is not
    // differentiable at u = 0 (a finite-difference Newton step there sees a jump to the viscosity
    // of a vanishing strain rate), and it is Picard's first iterate anyway.
    strainRates_ = false;
    PetscCall(assemble());
    PetscCall(KSPSetOperators(stokes_.ksp(), stokes_.matrix(), stokes_.matrix()));  // not Newton's J (SNES sets its own)
    SolveReport report;
    PetscCall(stokes_.solve(&report));
    PetscCheck(report.reason > 0 && report.finite, comm_, PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT ": the power law's first (linear) solve did not converge: %s",
               t_.step, KSPConvergedReasons[report.reason]);
    startIts = report.iterations;
  }
  if (!assembledAt_) {  // the splits and null space need an assembled matrix
    PetscCall(formFunction(snes_, x, snesResidual_, this));
    PetscCall(stokes_.prepareSolver());
  }
  if (newton_ && !jacobian_) PetscCall(stokes_.createJacobian(&jacobian_));  // A's pattern is known now
  // |F| cannot fall below the round-off of A u and b: an absolute floor of 1e-13 |b| (the user's
  // -snes_atol when larger). The linear solves stop there too (or at -stokes_ksp_atol if larger):
  // a tighter floor lies below what one LU application reaches (1.3e-14 |b| on the power-law
  // fletcher at 32 x 64), and FGMRES would iterate on rounding noise.
  PetscReal atol, rtol, stol, bnorm, kRtol, kAtol, kDtol;
  PetscInt maxIt, maxF, kMaxIt;
  KSP ksp = stokes_.ksp();
  PetscCall(SNESGetTolerances(snes_, &atol, &rtol, &stol, &maxIt, &maxF));
  PetscCall(KSPGetTolerances(ksp, &kRtol, &kAtol, &kDtol, &kMaxIt));
  PetscCall(VecNorm(stokes_.rhs(), NORM_2, &bnorm));
  // An absolute tolerance no smaller than |b| would end the solve before it starts.
  PetscCheck(bnorm == 0 || kAtol < bnorm, comm_, kInputError, "option -stokes_ksp_atol %g: not below the right-hand side's norm %g, so \"converged\" would mean nothing; lower it",
             (double)kAtol, (double)bnorm);
  PetscCheck(bnorm == 0 || atol < bnorm, comm_, kInputError, "option -snes_atol %g: not below the right-hand side's norm %g, so \"converged\" would mean nothing; lower it",
             (double)atol, (double)bnorm);
  const PetscReal floor = std::max(atol, 1e-13 * bnorm);
  PetscCall(KSPSetTolerances(ksp, kRtol, std::max(kAtol, floor), kDtol, kMaxIt));
  solveTime_.begin();
  PetscCall(PetscLogStagePush(stageSolve_));
  PetscCall(stokes_.projectUpdates(true));
  NonlinearProgress progress;
  if (!newton_) {
    PetscCall(nonlinearPhase(false, floor, rtol, &progress));
  } else {
    // Newton's basin from the Newtonian start is small: Picard until |F| has fallen by the
    // switch (as LaMEM and ASPECT do), then the tangent with its line search to the end; a
    // Newton phase that stalls hands back to Picard, which contracts wherever it starts.
    const bool picardFirst = newtonSwitch_ < 1;
    if (picardFirst) PetscCall(nonlinearPhase(false, floor, std::max(rtol, newtonSwitch_), &progress));
    const PetscReal target = std::max(floor, rtol * progress.initialNorm);
    bool tangent = false;
    if (!picardFirst) {
      PetscCall(nonlinearPhase(tangent = true, floor, rtol, &progress));
    } else if (progress.reason > 0 && progress.norm > target && progress.reason != SNES_CONVERGED_SNORM_RELATIVE) {
      PetscCall(nonlinearPhase(tangent = true, target, 0.0, &progress));
    }
    if (tangent && progress.reason <= 0 && progress.reason != SNES_DIVERGED_FNORM_NAN) {
      PetscCall(PetscPrintf(comm_, "step %" PetscInt_FMT ": Newton stopped (%s at |F| = %.3e); Picard continues\n", t_.step, SNESConvergedReasons[progress.reason],
                            (double)progress.norm));
      const PetscReal start = progress.initialNorm > 0 ? progress.initialNorm : progress.norm;
      PetscCall(nonlinearPhase(false, std::max(floor, rtol * start), 0.0, &progress));
    }
  }
  PetscCall(stokes_.projectUpdates(false));
  PetscCall(PetscLogStagePop());
  solveTime_.end();
  PetscCall(KSPSetTolerances(ksp, kRtol, kAtol, kDtol, kMaxIt));
  *residual = progress.norm;
  *iterations = progress.linear + startIts;
  t_.nonlinearIterations.push_back((long)progress.iterations);
  if (progress.reason <= 0) {  // the series and a "failed" summary follow (recordFailure)
    SETERRQ(comm_, PETSC_ERR_NOT_CONVERGED, "step %" PetscInt_FMT ": the nonlinear (power-law) solve did not converge: %s after %" PetscInt_FMT " iterations, |F| = %g (-snes_* options, -snes_monitor shows the history; a power law whose rate nearly vanishes somewhere needs -mat_<k>_strain_rate_min or -mat_<k>_eta_max)",
            t_.step, SNESConvergedReasons[progress.reason], progress.iterations, (double)*residual);
  }
  PetscCall(stokes_.fixPressureConstant(x));
  PetscFunctionReturn(0);
}

// The scene's layer-following mesh, and the worst element shape it has reached: a warning
// the first time an angle falls below 30 degrees.
PetscErrorCode Simulation::followLayers() {
  PetscFunctionBeginUser;
  PetscCall(PetscLogEventBegin(logEvents().followLayers, 0, 0, 0, 0));
  PetscCall(scene_->followLayers(mesh_));
  PetscCall(PetscLogEventEnd(logEvents().followLayers, 0, 0, 0, 0));
  if (!mesh_.columnar()) PetscFunctionReturn(0);
  const Mesh::Quality q = mesh_.quality();
  const bool wasFine = meshQuality_.angle >= 30;
  meshQuality_.aspect = std::max(meshQuality_.aspect, q.aspect), meshQuality_.angle = std::min(meshQuality_.angle, q.angle);
  if (wasFine && meshQuality_.angle < 30)
    PetscCall(PetscPrintf(comm_, "lamina: warning: step %" PetscInt_FMT ": the layer-following mesh has an element angle of %.1f degrees (aspect ratio %.1f): refine -mx, or -fold_layer_mesh flat\n",
                          t_.step, q.angle, q.aspect));
  PetscFunctionReturn(0);
}

// -time_order 2: the velocity at the midpoint t + dt/2 (particles, tracers and walls there).
PetscErrorCode Simulation::solveMidpoint(PetscReal time) {
  PetscFunctionBeginUser;
  if (needs_.stokes) {
    PetscInt its;
    PetscReal residual;
    stokes_.setReusePreconditioner(false);
    PetscCall(solveOnce(&its, &residual));
    t_.iterations.back() += (long)its;  // the step's count holds both solves
    PetscCall(updateVelocityLocal(stokes_.solution()));
  } else {
    PetscCall(fillPrescribedVelocity(mesh_, *scene_, time, prescribed_));
    PetscCall(updateVelocityLocal(prescribed_));
  }
  PetscFunctionReturn(0);
}

// One step's solves. Visco-elastic: predictor with the spin of the previous velocity (beta = 0),
// then correctors with the spin of the latest iterate (beta = 1) until |du| / |u| < picard_rtol;
// then the stress update.
PetscErrorCode Simulation::solveStep() {
  PetscFunctionBeginUser;
  const bool elastic = laws_.elastic;
  const MaterialLookup materials = [this](PetscInt id) -> const Material & { return scene_->material(id); };
  PetscInt its = 0, picard = 0;
  PetscReal residual = 0;
  for (;; ++picard) {
    if (elastic) {
      const PetscScalar *vl = nullptr;
      if (picard > 0 || t_.step > 0) PetscCall(VecGetArrayRead(velocityLocal_, &vl));
      PetscCall(carryParticleStress(model_, swarm_, vl, t_.previousDt));
      if (vl) PetscCall(VecRestoreArrayRead(velocityLocal_, &vl));
    }
    // Fixed-point correctors change only the right-hand side (the director is held), so the
    // matrix and its preconditioner are the predictor's.
    if (needs_.stokes) stokes_.setReusePreconditioner(elastic && picard > 0 && model_.coupling() == CorotationCoupling::FixedPoint);
    PetscInt solveIts;
    PetscCall(solveOnce(&solveIts, &residual));
    its += solveIts;
    if (!elastic) break;
    PetscCall(updateVelocityLocal(stokes_.solution()));
    if (options_.picardMaxIt == 0) break;  // predictor only: the corotation uses the previous step's spin
    if (picard > 0) {
      PetscReal du, un;
      PetscCall(VecAXPY(previous_, -1.0, stokes_.solution()));
      PetscCall(VecNorm(previous_, NORM_2, &du));
      PetscCall(VecNorm(stokes_.solution(), NORM_2, &un));
      if (options_.picardMonitor) PetscCall(PetscPrintf(comm_, "  corrector %" PetscInt_FMT "  |du|/|u| %.3e\n", picard, (double)(du / un)));
      if (du <= options_.picardRtol * un) break;
      if (picard >= options_.picardMaxIt) {
        SETERRQ(comm_, PETSC_ERR_NOT_CONVERGED,
                "step %" PetscInt_FMT ": visco-elastic corrector did not converge in %" PetscInt_FMT
                " iterations (|du|/|u| = %g; it cannot go below the Stokes solve's accuracy: -stokes_ksp_rtol well below -picard_rtol, or a direct solver)",
                t_.step, options_.picardMaxIt, (double)(du / un));
      }
    }
    PetscCall(VecCopy(stokes_.solution(), previous_));
  }
  t_.iterations.push_back((long)its);
  t_.residuals.push_back((double)residual);
  if (elastic) {
    t_.picardIterations.push_back((long)picard);
    const PetscScalar *vl;
    std::vector<double> spin;  // the elements' relative spins, for the Maxwell spin constraint
    if (laws_.spinHistory) PetscCall(stokes_.relativeSpin(&spin));
    PetscCall(VecGetArrayRead(velocityLocal_, &vl));
    PetscCall(updateParticleStress(model_, materials, swarm_, vl, laws_.spinHistory ? spin.data() : nullptr, t_.previousDt));
    PetscCall(VecRestoreArrayRead(velocityLocal_, &vl));
  }
  PetscFunctionReturn(0);
}

PetscErrorCode Simulation::nextTimeStep(PetscReal *dt) const {
  PetscFunctionBeginUser;
  const RunOptions &o = options_;
  const PetscScalar *vl;
  PetscCall(VecGetArrayRead(velocityLocal_, &vl));
  if (o.dt > 0) {
    // A fixed step is the user's choice up to Courant number 2 (warned above 1): beyond that
    // particles cross elements unseen and walls clamp them.
    PetscReal unit;
    PetscCall(courantStep(mesh_, vl, 1.0, &unit));
    const double courant = unit < PETSC_MAX_REAL ? o.dt / unit : 0;
    if (courant > 2) PetscCall(VecRestoreArrayRead(velocityLocal_, &vl));
    PetscCheck(courant <= 2, comm_, kInputError, "option -dt: step %" PetscInt_FMT ": -dt %g gives Courant number %.3g (at most 2; the Courant step is -courant %g)",
               t_.step, (double)o.dt, courant, (double)o.courant);
    if (courant > 1) PetscCall(PetscPrintf(comm_, "lamina: warning: step %" PetscInt_FMT ": -dt %g gives Courant number %.3g (> 1)\n", t_.step, (double)o.dt, courant));
    *dt = o.dt;
  } else PetscCall(courantStep(mesh_, vl, o.courant, dt));
  PetscCall(VecRestoreArrayRead(velocityLocal_, &vl));
  if (o.dt > 0 && !dtCapWarned_) {  // a fixed step the caps shorten: said once, naming the cap
    const bool elasticCap = laws_.elastic && model_.dtElastic() < std::min(o.dt, o.run.dtMax);
    if (elasticCap || o.dt > o.run.dtMax)
      PetscCall(PetscPrintf(comm_, "lamina: warning: -dt %g is larger than %s %g; the step is %g\n", (double)o.dt, elasticCap ? "-dt_elastic" : "-dt_max",
                            elasticCap ? (double)model_.dtElastic() : (double)o.run.dtMax, elasticCap ? (double)model_.dtElastic() : (double)o.run.dtMax));
    dtCapWarned_ = true;
  }
  *dt = std::min({*dt, o.run.dtMax, o.run.maxTime - t_.time});
  if (laws_.elastic) *dt = std::min(*dt, model_.dtElastic());  // the advection step never exceeds dt_e
  // Land on the final shortening exactly.
  if (o.run.closingVelocity > 0) *dt = std::min(*dt, (o.run.maxShortening - t_.shortening) * length0_ / o.run.closingVelocity);
  PetscCheck(*dt > 0 && *dt < PETSC_MAX_REAL, comm_, kInputError, "step %" PetscInt_FMT ": no time step (zero velocity and no -dt or -dt_max)", t_.step);
  PetscFunctionReturn(0);
}

PetscErrorCode Simulation::advance(PetscReal dt) {
  PetscFunctionBeginUser;
  const AdvectionScheme scheme = particleOptions_.advection;
  const Box start = mesh_.box();
  if (options_.timeOrder == 1 || !(particles_ || options_.run.closingVelocity > 0)) PetscCall(move({dt, scheme, AdvanceStage::Whole}, start));
  else {  // explicit midpoint in time: to t + dt/2 with v(t), solve there, the whole step with that
    PetscCall(move({0.5 * dt, scheme, AdvanceStage::Predictor}, start));
    PetscCall(solveMidpoint(t_.time + 0.5 * dt));
    PetscCall(move({dt, scheme, AdvanceStage::Corrector}, start));
  }
  PetscFunctionReturn(0);
}

// Particles, tracers and walls by one move; the walls travel V/2 move.dt each from `from`.
// Population control and the finiteness check follow the step's last move only.
PetscErrorCode Simulation::move(const AdvanceStep &move, const Box &from) {
  PetscFunctionBeginUser;
  particleTime_.begin();
  PetscCall(PetscLogStagePush(stageParticles_));
  const PetscScalar *vl;
  PetscCall(VecGetArrayRead(velocityLocal_, &vl));
  PetscCall(scene_->observer().advance(sceneState(vl), move));
  if (particles_) PetscCall(swarm_.move(vl, move, t_.step + 1, CarriedRate{directorEvolutionRate, finishDirector, directorEvolutionRate3, finishDirector3}));
  PetscCall(VecRestoreArrayRead(velocityLocal_, &vl));
  if (options_.run.closingVelocity > 0) {  // the mesh follows the walls (same element shares)
    const double half = 0.5 * options_.run.closingVelocity * move.dt;
    PetscCall(mesh_.remapX(from.x0 + half, from.x1 - half));
    t_.shortening = 1 - (mesh_.box().x1 - mesh_.box().x0) / length0_;
    if (options_.run.closingVelocityY != 0) {  // 3-D constriction (> 0) or flattening (< 0)
      const double halfY = 0.5 * options_.run.closingVelocityY * move.dt;
      PetscCall(mesh_.remap(1, from.y0 + halfY, from.y1 - halfY));
    }
  }
  PetscCall(followLayers());
  if (particles_) {
    const PetscInt clamped = swarm_.counts().clamped;
    PetscCall(swarm_.relocate(t_.step + 1));
    if (move.stage != AdvanceStage::Predictor) {
      PetscCall(swarm_.controlPopulation(particleOptions_.minimum, particleOptions_.maximum, t_.step + 1));
      PetscCall(swarm_.checkFinite(t_.step + 1));
    }
    if (swarm_.counts().clamped > clamped)
      PetscCall(PetscPrintf(comm_, "lamina: warning: step %" PetscInt_FMT ": %" PetscInt_FMT " particles pushed through a wall were put back on it (time step too long?)\n",
                            t_.step, swarm_.counts().clamped - clamped));
  }
  PetscCall(PetscLogStagePop());
  particleTime_.end();
  PetscFunctionReturn(0);
}

namespace {
// Runs a write whose failure comes from deep inside PETSc or HDF5 (a full disk, a quota): the
// error becomes one line saying what was not written, without HDF5's stack or a traceback.
template <class Body>
PetscErrorCode reportingWriteFailure(const std::string &what, const char *kept, Body &&body) {
  PetscFunctionBeginUser;
  PetscErrorCode ierr;
  {
    QuietHdf5 quiet;
    PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
    ierr = body();
    PetscCall(PetscPopErrorHandler());
  }
  PetscCheck(!ierr, PETSC_COMM_SELF, ierr == kInputError ? kInputError : PETSC_ERR_FILE_WRITE, "option -output_dir: %s not written (%s; a full disk?); %s",
             what.c_str(), errorText(ierr).c_str(), kept);
  PetscFunctionReturn(0);
}
} // namespace

PetscErrorCode Simulation::writeOutput(bool last) {
  PetscFunctionBeginUser;
  if (outputOptions_.every <= 0 || !(t_.step % outputOptions_.every == 0 || last)) {
    // Without output the summary still says "running" from the first solve on, so that a job
    // killed before its end leaves one (its lock then names the dead process).
    if (!runningSaid_ && !last) PetscCall(writeSummary("running"));
    runningSaid_ = true;
    PetscFunctionReturn(0);
  }
  runningSaid_ = true;
  outputTime_.begin();
  PetscCall(PetscLogStagePush(stageOutput_));
  PetscCall(reportingWriteFailure("step " + std::to_string((long)t_.step), "the steps before it are kept",
                                  [&] { return output_.write(mesh_, state_, particles_ ? &swarm_ : nullptr, t_.step, t_.time, t_.shortening); }));
  PetscCall(writeSeries());
  PetscCall(PetscLogStagePop());
  outputTime_.end();
  if (!last) PetscCall(writeSummary("running"));  // the last one follows the run's diagnostics
  PetscFunctionReturn(0);
}

// The JSON summary of the run so far; status running | complete | stopped | failed.
PetscErrorCode Simulation::writeSummary(const char *status) {
  PetscFunctionBeginUser;
  if (!options_.summary[0]) PetscFunctionReturn(0);
  diagnosticsTime_.begin();
  JsonObject diagnostics;
  {
    const PetscScalar *vl;
    PetscCall(VecGetArrayRead(velocityLocal_, &vl));
    PetscCall(scene_->observer().diagnostics(sceneState(vl), diagnostics));
    PetscCall(VecRestoreArrayRead(velocityLocal_, &vl));
  }
  diagnosticsTime_.end();
  PetscMPIInt size;
  PetscCallMPI(MPI_Comm_size(comm_, &size));
  JsonObject s, wall, weights;
  PetscInt nFinal = 0;
  if (particles_) PetscCall(swarm_.globalCount(&nFinal));
  const ParticleCounts &pc = swarm_.counts();
  s.set("status", status);
  s.set("scene", scene_->name());
  s.set("element", element_->name());
  s.set("ranks", (long)size);
  std::vector<long> rankGrid{(long)mesh_.ranksX(), (long)mesh_.ranksY()};
  if (dim_ == 3) rankGrid.push_back((long)mesh_.ranks(2));
  s.set("rank_grid", rankGrid);
  {  // the estimate checked at start against the peak resident size so far (largest rank)
    struct rusage usage;
    getrusage(RUSAGE_SELF, &usage);
    double peak = 1024.0 * (double)usage.ru_maxrss;
    PetscCallMPI(MPI_Allreduce(MPI_IN_PLACE, &peak, 1, MPI_DOUBLE, MPI_MAX, comm_));
    JsonObject memory;
    memory.set("estimate_per_rank", memoryEstimate_);
    memory.set("peak_per_rank", peak);
    s.set("memory_bytes", memory);
  }
  if (mesh_.columnar()) {
    JsonObject quality;
    quality.set("worst_aspect_ratio", meshQuality_.aspect);
    quality.set("smallest_angle_degrees", meshQuality_.angle);
    s.set("layer_following_mesh", quality);
  }
  s.set("mx", (long)mesh_.mx());
  s.set("my", (long)mesh_.my());
  s.set("dofs", (long)(needs_.stokes ? mesh_.globalSize() : 0));
  s.set("steps", (long)t_.step);
  s.set("time", (double)t_.time);
  s.set("shortening", (double)t_.shortening);
  s.set("times", t_.times);
  s.set("particles_initial", (long)pc.initial);
  s.set("particles_final", (long)nFinal);
  s.set("particles_lost", (long)(pc.expected() - nFinal));
  s.set("particles_added", (long)pc.added);
  s.set("particles_removed", (long)pc.removed);
  s.set("particles_clamped", (long)pc.clamped);
  s.set("particles_migrated", (long)pc.migrated);
  if (particles_) {
    const WeightReport &w = swarm_.weights();
    weights.set("area_error", (double)w.areaError);
    weights.set("moment_error", (double)w.momentError);
    weights.set("fallback_elements", (long)w.fallbacks);
    weights.set("min_per_element", (long)w.minPerElement);
    weights.set("max_per_element", (long)w.maxPerElement);
    s.set("particle_weights", weights);
  }
  s.set("stokes_iterations", t_.iterations);
  if (laws_.elastic) s.set("picard_iterations", t_.picardIterations);
  if (laws_.nonlinear) s.set("nonlinear_iterations", t_.nonlinearIterations);
  s.set("stokes_residuals", t_.residuals);
  PetscCall(gridScale_.diagnostics(s));
  PetscCall(elasticLoad_.diagnostics(s));
  wall.set("setup", setupTime_.seconds);
  wall.set("assembly", assemblyTime_.seconds);
  wall.set("solve", solveTime_.seconds);
  wall.set("particles", particleTime_.seconds);
  wall.set("diagnostics", diagnosticsTime_.seconds);
  wall.set("output", outputTime_.seconds);
  wall.set("checkpoint", checkpointTime_.seconds);
  wall.set("total", MPI_Wtime() - wallStart_);
  s.set("wall_seconds", wall);
  s.set("diagnostics", diagnostics);
  s.set("output_xdmf", outputOptions_.every > 0 ? output_.xdmfPath() : std::string());
  s.set("restarted_from", std::string(options_.restart));
  s.set("run_id", runId_);
  if (!failureReason_.empty()) s.set("reason", failureReason_);
  PetscCall(writeFileAtomically(comm_, options_.summary, s.render() + "\n"));
  PetscFunctionReturn(0);
}

// Before the first solve, and read-only: everything the run will write can be written (the
// output directory, held by no other run and holding no file Lamina did not write, with room
// for a step; the summary and the series files new or Lamina's own), so that no path problem
// appears hours later and a refused run leaves every file as it was.
PetscErrorCode Simulation::preflight() {
  PetscFunctionBeginUser;
  PetscCall(requireDistinctOutputs());
  if (outputOptions_.every > 0 || checkpointing()) {
    // The directory a checkpoint was written to: DIR of DIR/checkpoint/checkpoint.h5.
    const std::string home = options_.restart[0] ? checkpointHome(checkpointFile(options_.restart)) : std::string();
    output_.setRunId(runId_);
    PetscCall(output_.inspect(options_.restart[0] != 0, outputOptions_, home, namesInOutputDirectory()));
  }
  if (outputOptions_.every > 0) {
    PetscInt n = 0;
    if (particles_) PetscCall(swarm_.globalCount(&n));
    const double nodes = (double)mesh_.nodesX() * mesh_.nodesY(), cells = (double)mesh_.mx() * mesh_.my();
    PetscCall(output_.requireSpace(8.0 * (4 * nodes + 2 * cells + 10.0 * n)));
  }
  for (const SeriesFile &f : scene_->observer().seriesFiles())
    if (!f.path.empty()) PetscCall(requireWritableOutput(comm_, f.path, f.option, f.signature, !nameInOutputDirectory(f.path).empty()));
  if (options_.summary[0]) PetscCall(requireWritableOutput(comm_, options_.summary, "-summary", kSummarySignature, !nameInOutputDirectory(options_.summary).empty()));
  summaryChecked_ = true;
  PetscFunctionReturn(0);
}

// A file's name in the output directory when it lies directly there (and the run has one), else "".
std::string Simulation::nameInOutputDirectory(const std::string &path) const {
  if (!(outputOptions_.every > 0 || checkpointing())) return "";
  const std::string home = canonicalPath(std::string(outputOptions_.directory) + "/x"), c = canonicalPath(path);
  const std::string prefix = home.substr(0, home.size() - 1);  // ".../DIR/"
  return c.compare(0, prefix.size(), prefix) == 0 && c.find('/', prefix.size()) == std::string::npos ? c.substr(prefix.size()) : "";
}

// The names the run writes in its output directory besides its steps and XDMF: the series, the
// checkpoint, and a summary or series the user put there.
std::vector<std::string> Simulation::namesInOutputDirectory() const {
  std::vector<std::string> names;
  for (const SeriesFile &f : scene_->observer().seriesFiles()) {
    if (f.path.empty() && outputOptions_.every > 0) names.push_back(f.name);
    else if (!f.path.empty() && !nameInOutputDirectory(f.path).empty()) names.push_back(nameInOutputDirectory(f.path));
  }
  if (options_.summary[0] && !nameInOutputDirectory(options_.summary).empty()) names.push_back(nameInOutputDirectory(options_.summary));
  if (checkpointing()) names.push_back("checkpoint/"), names.push_back("checkpoint/checkpoint.h5");
  return names;
}

// After the first solve, when every option has been read and checked: from here the run writes.
PetscErrorCode Simulation::commitOutputs() {
  PetscFunctionBeginUser;
  if (outputOptions_.every > 0 || checkpointing()) PetscCall(output_.commit(mesh_, namesInOutputDirectory()));
  committed_ = true;
  PetscFunctionReturn(0);
}

// No file a user names (-summary, the series files) may be one the run writes anyway (the
// XDMF, a step file, the checkpoint, the lock) or the checkpoint it restarts from, nor another
// named file: each would silently overwrite the other.
PetscErrorCode Simulation::requireDistinctOutputs() const {
  PetscFunctionBeginUser;
  std::vector<std::pair<std::string, std::string>> named;  // (canonical path, option)
  if (options_.summary[0]) named.emplace_back(canonicalPath(options_.summary), "-summary");
  std::vector<std::pair<std::string, std::string>> reserved;  // (canonical path, what it is)
  for (const SeriesFile &f : scene_->observer().seriesFiles()) {
    const std::string path = seriesPath(f, outputOptions_.directory, outputOptions_.every > 0);
    if (path.empty()) continue;
    if (f.path.empty()) reserved.emplace_back(canonicalPath(path), "the series file " + f.name);
    else named.emplace_back(canonicalPath(path), f.option);
  }
  const std::string dir = canonicalPath(std::string(outputOptions_.directory) + "/x");
  const std::string home = dir.substr(0, dir.size() - 1), scene = scene_->name();
  if (outputOptions_.every > 0 || checkpointing()) {
    reserved.emplace_back(home + scene + ".xdmf", "the XDMF file");
    reserved.emplace_back(home + ".lamina.lock", "the lock");
    reserved.emplace_back(home + ".lamina.run", "the run's identity file");
    reserved.emplace_back(home + "checkpoint", "the checkpoint directory");
    reserved.emplace_back(canonicalPath(checkpointPath()), "the checkpoint");
  }
  if (options_.restart[0]) reserved.emplace_back(canonicalPath(checkpointFile(options_.restart)), "the checkpoint it restarts from");
  const std::string stepPrefix = home + scene + "_";
  auto isStepFile = [&](const std::string &p) {  // DIR/<scene>_NNNNN.h5 (or its .tmp)
    if (p.compare(0, stepPrefix.size(), stepPrefix) != 0) return false;
    const std::string rest = p.substr(stepPrefix.size());
    return rest.size() >= 8 && std::all_of(rest.begin(), rest.begin() + 5, ::isdigit) && (rest.substr(5) == ".h5" || rest.substr(5) == ".h5.tmp");
  };
  for (size_t a = 0; a < named.size(); ++a) {
    std::string clash;
    for (const auto &[path, what] : reserved)
      if (named[a].first == path || named[a].first == path + ".tmp") clash = what;
    if ((outputOptions_.every > 0 || checkpointing()) && isStepFile(named[a].first)) clash = "a step file";
    struct stat st;
    if (stat(named[a].first.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) clash = "a directory (a file name is needed)";
    for (size_t b = 0; b < a && clash.empty(); ++b)
      if (named[a].first == named[b].first) clash = "the file of option " + named[b].second;
    PetscCheck(clash.empty(), comm_, kInputError, "option %s: '%s' is %s; name another file", named[a].second.c_str(), named[a].first.c_str(), clash.c_str());
  }
  PetscFunctionReturn(0);
}

// A refusal (bad input found before the run writes) leaves every file as it was; a failure
// after the checks says "failed" in the summary.
void Simulation::recordFailure(PetscErrorCode error, bool collective) {
  if (committed_) output_.abandon();  // (the lock a rank failing alone would leave)
  if (!summaryChecked_ || (!committed_ && isBadInput(error))) return;
  // A rank failing alone before the commit cannot make the directory (collective): a new summary
  // inside it would be a file its manifest does not list.
  if (!collective && !committed_ && !nameInOutputDirectory(options_.summary).empty() && pathKind(options_.summary) == PathKind::Missing) return;
  failureReason_ = errorText(error);
  PetscMPIInt rank = 0;
  MPI_Comm_rank(comm_, &rank);
  if (collective) {
    PetscPushErrorHandler(PetscReturnErrorHandler, NULL);
    // A run failure (every check passed, the first solve did not) commits: its directory then
    // holds the "failed" summary and the series so far.
    PetscErrorCode e = committed_ ? 0 : commitOutputs();
    if (!e) e = writeSeries();
    if (!e) e = writeSummary("failed");
    PetscPopErrorHandler();
    if (!e || rank != 0) return;
  }
  JsonObject s;
  s.set("status", "failed");
  s.set("reason", failureReason_);
  s.set("scene", scene_ ? std::string(scene_->name()) : std::string());
  s.set("steps", (long)t_.step);
  s.set("time", (double)t_.time);
  s.set("run_id", runId_);
  const std::string path = options_.summary, tmp = path + ".tmp" + std::to_string(rank);
  const int fd = open(tmp.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);  // never another program's file
  bool written = false;
  if (FILE *f = fd >= 0 ? fdopen(fd, "w") : nullptr) {
    const bool ok = std::fputs((s.render() + "\n").c_str(), f) >= 0;
    written = std::fclose(f) == 0 && ok && std::rename(tmp.c_str(), path.c_str()) == 0;
    if (!written) std::remove(tmp.c_str());
  }
  // A full disk has no room for a second file: the summary (Lamina's, checked at the preflight)
  // is rewritten in place, its old blocks freed first.
  if (!written && pathKind(path) == PathKind::Regular)
    if (FILE *f = std::fopen(path.c_str(), "w")) std::fputs((s.render() + "\n").c_str(), f), std::fclose(f);
}

PetscErrorCode Simulation::writeSeries() const {
  return writeSeriesFiles(comm_, scene_->observer().seriesFiles(), outputOptions_.directory, outputOptions_.every > 0);
}

bool Simulation::checkpointing() const { return options_.checkpointEvery > 0 || options_.checkpointWall > 0; }

std::string Simulation::checkpointPath() const { return std::string(outputOptions_.directory) + "/checkpoint/checkpoint.h5"; }

// Collective: a signal on any rank, the step count or the wall time since the last checkpoint.
PetscErrorCode Simulation::checkpointDue(bool *due, int *signal) {
  PetscFunctionBeginUser;
  int local[2] = {(int)gStopSignal, (int)(options_.checkpointWall > 0 && MPI_Wtime() - lastCheckpointWall_ >= 60 * options_.checkpointWall)},
      global[2];
  PetscCallMPI(MPI_Allreduce(local, global, 2, MPI_INT, MPI_MAX, comm_));
  *signal = global[0];
  *due = global[0] || global[1] || (options_.checkpointEvery > 0 && t_.step % options_.checkpointEvery == 0);
  PetscFunctionReturn(0);
}

PetscErrorCode Simulation::archive(Archive &ar) {
  PetscFunctionBeginUser;
  std::string scene = scene_->name();
  PetscCall(ar.text("run/scene", &scene));
  bool hasId = !ar.reading();
  if (!hasId) PetscCall(ar.has("run/id", &hasId));
  if (hasId) PetscCall(ar.text("run/id", &runId_));  // a checkpoint older than ids: the restart's own
  PetscCheck(scene == scene_->name(), comm_, kInputError, "option -restart: the checkpoint is of scene %s, not %s", scene.c_str(), scene_->name());
  PetscCall(ar.integer("run/step", &t_.step));
  PetscCall(ar.real("run/time", &t_.time));
  PetscCall(ar.real("run/shortening", &t_.shortening));
  PetscCall(ar.real("run/previous_dt", &t_.previousDt));
  PetscCall(ar.integers("run/stokes_iterations", &t_.iterations));
  PetscCall(ar.integers("run/picard_iterations", &t_.picardIterations));
  PetscCall(ar.integers("run/nonlinear_iterations", &t_.nonlinearIterations));
  PetscCall(ar.reals("run/stokes_residuals", &t_.residuals));
  PetscCall(ar.reals("run/times", &t_.times, true));
  if (ar.reading()) {  // a value no run could have written is damage
    const bool finite = std::isfinite(t_.time) && std::isfinite(t_.shortening) && std::isfinite(t_.previousDt);
    PetscCheck(finite && t_.step >= 0 && t_.time >= 0 && t_.previousDt >= 0 && t_.shortening > -1 && t_.shortening < 1, comm_, kInputError,
               "checkpoint: run/step, run/time, run/previous_dt or run/shortening out of range (step %" PetscInt_FMT ", time %g, dt %g, shortening %g)",
               t_.step, (double)t_.time, (double)t_.previousDt, (double)t_.shortening);
    PetscCheck(std::is_sorted(t_.times.begin(), t_.times.end()) && (t_.times.empty() || t_.times.back() <= t_.time), comm_, kInputError,
               "checkpoint: run/times are not increasing up to run/time");
  }
  PetscCall(gridScale_.archive(ar));
  PetscCall(elasticLoad_.archive(ar));
  PetscCall(mesh_.archive(ar));
  if (needs_.stokes) PetscCall(stokes_.archive(ar));
  if (particles_) PetscCall(swarm_.archive(ar));
  if (particles_ && ar.reading()) PetscCall(swarm_.requireMaterialsBelow(scene_->materialCount()));
  PetscCall(output_.archive(ar));
  PetscCall(scene_->observer().archive(ar));
  PetscFunctionReturn(0);
}

// Written under a temporary name and renamed when complete: the previous checkpoint stays
// usable until then, and a killed write leaves no complete-looking file.
PetscErrorCode Simulation::writeCheckpoint() {
  PetscFunctionBeginUser;
  checkpointTime_.begin();
  PetscCall(PetscLogStagePush(stageCheckpoint_));
  const std::string path = checkpointPath(), tmp = path + ".tmp";
  PetscCall(makeDirectories(comm_, std::string(outputOptions_.directory) + "/checkpoint", "-output_dir"));
  PetscCall(output_.record({"checkpoint/", "checkpoint/checkpoint.h5"}));
  {  // room for another checkpoint as large as the last: a full disk stops every rank here, before
     // HDF5 fails on the rank that writes metadata alone
    double need = 0, available = 1e300;
    PetscMPIInt rank;
    PetscCallMPI(MPI_Comm_rank(comm_, &rank));
    struct stat st;
    struct statvfs fs;
    if (rank == 0 && stat(path.c_str(), &st) == 0) need = (double)st.st_size;
    if (rank == 0 && statvfs((std::string(outputOptions_.directory) + "/checkpoint").c_str(), &fs) == 0) available = (double)fs.f_bavail * (double)fs.f_frsize;
    double both[2] = {need, available};
    PetscCallMPI(MPI_Bcast(both, 2, MPI_DOUBLE, 0, comm_));
    PetscCheck(both[1] >= 1.5 * both[0], comm_, PETSC_ERR_FILE_WRITE, "'%s' has %.3g MB free, a checkpoint needs about %.3g MB", outputOptions_.directory, both[1] / 1e6,
               both[0] / 1e6);
  }
  output_.writingTo(tmp);
  std::unique_ptr<Archive> ar;
  PetscCall(Archive::open(comm_, tmp, true, &ar));
  PetscCall(faultPoint(comm_, "checkpoint_write"));
  std::string options = givenOptions_;
  PetscCall(ar->text("run/options", &options));
  PetscCall(archive(*ar));
  bool complete = true;
  PetscCall(ar->flag("run/complete", &complete));
  PetscCall(ar->close());
  PetscMPIInt rank;
  PetscCallMPI(MPI_Comm_rank(comm_, &rank));
  int ok = 1;
  if (rank == 0) ok = std::rename(tmp.c_str(), path.c_str()) == 0;
  PetscCallMPI(MPI_Bcast(&ok, 1, MPI_INT, 0, comm_));
  PetscCheck(ok, comm_, PETSC_ERR_FILE_WRITE, "cannot rename %s to %s", tmp.c_str(), path.c_str());
  output_.writingTo("");
  lastCheckpointWall_ = MPI_Wtime();
  PetscCall(PetscLogStagePop());
  checkpointTime_.end();
  PetscCall(PetscPrintf(comm_, "checkpoint: step %" PetscInt_FMT " written to %s (%.2f s)\n", t_.step, path.c_str(), lastCheckpointWall_ - checkpointTime_.start));
  PetscFunctionReturn(0);
}


PetscErrorCode Simulation::readCheckpoint() {
  PetscFunctionBeginUser;
  const double start = MPI_Wtime();
  // A damaged file fails deep inside PETSc or HDF5: the error is caught here and named in one line.
  PetscCall(PetscPushErrorHandler(PetscReturnErrorHandler, NULL));
  PetscErrorCode ierr = readArchive(checkpointFile(options_.restart));
  PetscCall(PetscPopErrorHandler());
  if (ierr) {
    std::string why = errorText(ierr);
    if (why.rfind("option -restart:", 0) == 0) why = why.substr(17);
    SETERRQ(PETSC_COMM_SELF, kInputError, "option -restart: %s%s", ierr == kInputError ? "" : "the checkpoint cannot be read: ", why.c_str());
  }
  if (needs_.stokes) PetscCall(updateVelocityLocal(stokes_.solution()));
  PetscCall(PetscPrintf(comm_, "restart: step %" PetscInt_FMT ", time %.6e from %s (%.2f s)\n", t_.step, (double)t_.time, options_.restart,
                        MPI_Wtime() - start));
  PetscFunctionReturn(0);
}

PetscErrorCode Simulation::readArchive(const std::string &file) {
  PetscFunctionBeginUser;
  std::unique_ptr<Archive> ar;
  PetscCall(Archive::open(comm_, file, false, &ar));
  PetscCall(faultPoint(comm_, "checkpoint_read"));
  PetscCall(archive(*ar));
  PetscCall(ar->close());
  PetscFunctionReturn(0);
}

PetscErrorCode Simulation::run(bool *stopped) {
  PetscFunctionBeginUser;
  *stopped = false;
  const RunOptions &o = options_;
  for (;;) {
    if (needs_.stokes) {
      PetscCall(solveStep());
      state_ = stokes_.solution();
    } else {
      PetscCall(fillPrescribedVelocity(mesh_, *scene_, t_.time, prescribed_));
      state_ = prescribed_;
    }
    PetscCall(updateVelocityLocal(state_));
    if (!solverOptionsChecked_) PetscCall(checkUnusedOptions(comm_, true, options_.allowUnused));
    solverOptionsChecked_ = true;
    if (!committed_) PetscCall(commitOutputs());
    t_.times.push_back((double)t_.time);
    diagnosticsTime_.begin();
    {
      const PetscScalar *vl;
      PetscCall(VecGetArrayRead(velocityLocal_, &vl));
      const MaterialLookup materials = [this](PetscInt id) -> const Material & { return scene_->material(id); };
      PetscCall(gridScale_.measure(mesh_, swarm_, materials, vl, t_.step));
      const Box box = mesh_.box();
      PetscCall(elasticLoad_.measure(swarm_, materials, [this, &box](PetscInt k) { return scene_->layerThickness(k, box); }, t_.step));
      PetscCall(scene_->observer().observe(sceneState(vl)));
      PetscCall(VecRestoreArrayRead(velocityLocal_, &vl));
    }
    diagnosticsTime_.end();
    const bool last = t_.step >= o.run.maxSteps || t_.time >= o.run.maxTime * (1 - 1e-12) ||
                      (o.run.closingVelocity > 0 && t_.shortening >= o.run.maxShortening * (1 - 1e-12));
    PetscCall(writeOutput(last));
    const PetscReal solveShortening = t_.shortening;
    PetscReal dt = 0;
    if (!last) {
      PetscCall(nextTimeStep(&dt));
      PetscCall(advance(dt));
    }
    PetscInt nParticles = 0;
    if (particles_) PetscCall(swarm_.globalCount(&nParticles));
    char corrector[32] = "";
    if (laws_.elastic) PetscCall(PetscSNPrintf(corrector, sizeof corrector, "  picard %ld", t_.picardIterations.back()));
    PetscCall(PetscPrintf(comm_, "step %4" PetscInt_FMT "  time %.6e  shortening %.4f  dt %.3e  its %3ld  residual %.3e  particles %" PetscInt_FMT
                                 "%s  wall %.2f s\n",
                          t_.step, (double)t_.time, (double)solveShortening, (double)dt, needs_.stokes ? t_.iterations.back() : 0L,
                          needs_.stokes ? t_.residuals.back() : 0.0, nParticles, corrector, MPI_Wtime() - wallStart_));
    if (last) break;
    t_.previousDt = dt;
    t_.time += dt;
    ++t_.step;
    output_.heartbeat();  // the lock shows this run alive
    // The top of the next step is what a checkpoint holds.
    bool due;
    int signal;
    PetscCall(checkpointDue(&due, &signal));
    if (due) PetscCall(reportingWriteFailure("the checkpoint", "the previous one is kept", [&] { return writeCheckpoint(); }));
    if (signal) {
      PetscCall(writeSeries());
      PetscCall(writeSummary("stopped"));
      PetscCall(PetscPrintf(comm_, "lamina: stopped by signal %d before step %" PetscInt_FMT "; continue with -restart %s\n", signal, t_.step,
                            checkpointPath().c_str()));
      *stopped = true;
      PetscFunctionReturn(0);
    }
  }
  if (outputOptions_.every > 0) PetscCall(PetscPrintf(comm_, "output: %s\n", output_.xdmfPath().c_str()));
  PetscCall(writeSeries());
  PetscCall(writeSummary("complete"));
  PetscFunctionReturn(0);
}

} // namespace lamina

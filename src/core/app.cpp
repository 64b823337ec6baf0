#include "lamina/app.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "lamina/options.hpp"
#include "lamina/output.hpp"
#include "lamina/particles.hpp"
#include "lamina/quadrature.hpp"
#include "lamina/scene.hpp"
#include "lamina/stokes.hpp"
#include "lamina/summary.hpp"
#include "lamina/viscoelastic.hpp"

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

struct PhaseTimer {
  double seconds = 0, start = 0;
  void begin() { start = MPI_Wtime(); }
  void end() { seconds += MPI_Wtime() - start; }
};

struct RunOptions {
  char scene[64] = "solcx";
  char element[32] = "q1p0";
  char outputDir[PETSC_MAX_PATH_LEN] = "output";
  char summary[PETSC_MAX_PATH_LEN] = "";
  PetscInt mx = 32, my = 32, outputEvery = 1;
  SceneDefaults run;
  Grading grading;
  PetscBool help = PETSC_FALSE, periodicX = PETSC_FALSE, directorFixed = PETSC_FALSE;
  PetscReal dt = 0, courant = 0.25;
  AdvectionScheme advection = AdvectionScheme::RK2;
  QuadratureKind quadrature = QuadratureKind::Gauss;
  GaussProperty gaussProperty = GaussProperty::Average;
  bool particles = false;
  ParticleLayout layout;
  PetscInt particlesMin = 0, particlesMax = 0;
  StressRate stressRate = StressRate::Director;
  PetscReal picardRtol = 1e-8;
  PetscInt picardMaxIt = 10;
  PetscBool picardMonitor = PETSC_FALSE;
  PenaltyQuadrature penaltyQuadrature = PenaltyQuadrature::OnePoint;
  PenaltyForm penaltyForm = PenaltyForm::Mixed;
};

PetscErrorCode readRunOptions(MPI_Comm comm, RunOptions *o, std::unique_ptr<Scene> *scene) {
  PetscFunctionBeginUser;
  PetscCall(PetscOptionsHasHelp(NULL, &o->help));
  const std::string available = SceneRegistry::instance().list();
  PetscOptionsBegin(comm, NULL, "Lamina run options", NULL);
  PetscCall(PetscOptionsString("-scene", ("Scene: " + available).c_str(), NULL, o->scene, o->scene, sizeof o->scene, NULL));
  PetscOptionsEnd();
  *scene = SceneRegistry::instance().create(o->scene);
  PetscCheck(*scene, comm, kInputError, "option -scene: unknown scene '%s' (available: %s)", o->scene, available.c_str());
  if (o->help) {  // list every scene's options, not just the selected one's
    for (const auto &e : SceneRegistry::instance().entries())
      if (e.first != o->scene) PetscCall(e.second.second()->setFromOptions(comm));
  }
  PetscCall((*scene)->setFromOptions(comm));
  o->run = (*scene)->defaults();
  o->periodicX = o->run.periodicX ? PETSC_TRUE : PETSC_FALSE;
  Box &box = o->run.box;
  const char *schemes[] = {"rk2", "rk4"}, *quadratures[] = {"gauss", "particles"}, *properties[] = {"average", "nearest"};
  // Gauss points with the element average of the particles' properties by default: with the
  // particles as quadrature points the solver stalls on element-scale forcing (doc/performance.md).
  PetscInt scheme = 0, quadrature = 0, property = 0;
  o->particlesMin = o->run.particlesMin;
  PetscOptionsBegin(comm, NULL, "Lamina mesh, time and output options", NULL);
  PetscCall(PetscOptionsInt("-mx", "Elements in x", NULL, o->mx, &o->mx, NULL));
  PetscCall(PetscOptionsInt("-my", "Elements in y", NULL, o->my, &o->my, NULL));
  PetscCall(PetscOptionsReal("-x0", "Box left", NULL, box.x0, &box.x0, NULL));
  PetscCall(PetscOptionsReal("-x1", "Box right", NULL, box.x1, &box.x1, NULL));
  PetscCall(PetscOptionsReal("-y0", "Box bottom", NULL, box.y0, &box.y0, NULL));
  PetscCall(PetscOptionsReal("-y1", "Box top", NULL, box.y1, &box.y1, NULL));
  PetscCall(PetscOptionsBool("-periodic_x", "Periodic in x", NULL, o->periodicX, &o->periodicX, NULL));
  PetscCall(PetscOptionsReal("-grid_ratio_x", "Last / first element width (geometric grading; 1 = uniform)", NULL, o->grading.ratioX, &o->grading.ratioX, NULL));
  PetscCall(PetscOptionsReal("-grid_ratio_y", "Last / first element height (geometric grading; 1 = uniform)", NULL, o->grading.ratioY, &o->grading.ratioY, NULL));
  PetscCall(PetscOptionsString("-element", "Element type (q1p0)", NULL, o->element, o->element, sizeof o->element, NULL));
  PetscCall(PetscOptionsInt("-max_steps", "Time steps after the first solve", NULL, o->run.maxSteps, &o->run.maxSteps, NULL));
  PetscCall(PetscOptionsReal("-max_time", "End time", NULL, o->run.maxTime, &o->run.maxTime, NULL));
  PetscCall(PetscOptionsReal("-dt", "Fixed time step (0: Courant step)", NULL, o->dt, &o->dt, NULL));
  const char *rates[] = {"director", "jaumann"};
  PetscInt rate = 0;
  PetscCall(PetscOptionsReal("-dt_elastic", "Elastic time step of the Maxwell update (visco-elastic scenes)", NULL, o->run.dtElastic, &o->run.dtElastic, NULL));
  PetscCall(PetscOptionsEList("-stress_rate", "Corotational stress rate: director spin W^n or continuum spin W", NULL, rates, 2, rates[rate], &rate, NULL));
  PetscCall(PetscOptionsReal("-picard_rtol", "Corrector iterations stop when |du| / |u| falls below this", NULL, o->picardRtol, &o->picardRtol, NULL));
  PetscCall(PetscOptionsInt("-picard_max_it", "Largest number of corrector iterations per step (0: predictor only)", NULL, o->picardMaxIt, &o->picardMaxIt, NULL));
  PetscCall(PetscOptionsBool("-picard_monitor", "Print |du| / |u| of every corrector iteration", NULL, o->picardMonitor, &o->picardMonitor, NULL));
  o->stressRate = rate == 1 ? StressRate::Jaumann : StressRate::Director;
  const char *penaltyRules[] = {"one_point", "full"};
  PetscInt penaltyRule = 0;
  PetscCall(PetscOptionsEList("-cosserat_penalty_quadrature", "Cosserat penalty terms: element centre or full rule", NULL, penaltyRules, 2,
                              penaltyRules[penaltyRule], &penaltyRule, NULL));
  o->penaltyQuadrature = penaltyRule == 1 ? PenaltyQuadrature::Full : PenaltyQuadrature::OnePoint;
  const char *forms[] = {"mixed", "penalty"};
  PetscInt form = 0;
  PetscCall(PetscOptionsEList("-cosserat_penalty_form", "One-point penalty: mixed (a multiplier per element) or a plain penalty stiffness", NULL,
                              forms, 2, forms[form], &form, NULL));
  o->penaltyForm = form == 1 ? PenaltyForm::Penalty : PenaltyForm::Mixed;
  PetscCall(PetscOptionsBool("-director_fixed", "Freeze the particles' directors (no evolution, paper eq. 1)", NULL, o->directorFixed, &o->directorFixed, NULL));
  PetscCall(PetscOptionsReal("-courant", "Fraction of an element a particle may travel per step", NULL, o->courant, &o->courant, NULL));
  PetscCall(PetscOptionsReal("-dt_max", "Largest time step", NULL, o->run.dtMax, &o->run.dtMax, NULL));
  PetscCall(PetscOptionsReal("-max_shortening", "Shortening box: end the run at this shortening 1 - L/L0", NULL, o->run.maxShortening, &o->run.maxShortening, NULL));
  PetscCall(PetscOptionsEList("-advection", "Particle advection scheme", NULL, schemes, 2, schemes[scheme], &scheme, NULL));
  PetscCall(PetscOptionsEList("-quadrature", "Assembly quadrature: Gauss points or the particles", NULL, quadratures, 2, quadratures[quadrature], &quadrature, NULL));
  PetscCall(PetscOptionsEList("-gauss_property", "With -quadrature gauss and particles: element average or nearest particle", NULL, properties, 2, properties[property], &property, NULL));
  PetscCall(PetscOptionsInt("-particles_per_cell_dim", "Particles per element per direction", NULL, o->layout.perCellDim, &o->layout.perCellDim, NULL));
  PetscCall(PetscOptionsReal("-particles_jitter", "Random displacement of the initial particles (fraction of a sub-cell)", NULL, o->layout.jitter, &o->layout.jitter, NULL));
  PetscCall(PetscOptionsInt("-particles_seed", "Seed of the jitter", NULL, o->layout.seed, &o->layout.seed, NULL));
  PetscCall(PetscOptionsInt("-particles_min", "Refill elements with fewer particles (0: off)", NULL, o->particlesMin, &o->particlesMin, NULL));
  PetscCall(PetscOptionsInt("-particles_max", "Thin elements with more particles (0: off)", NULL, o->particlesMax, &o->particlesMax, NULL));
  PetscCall(PetscOptionsString("-output_dir", "Directory for HDF5 + XDMF output", NULL, o->outputDir, o->outputDir, sizeof o->outputDir, NULL));
  PetscCall(PetscOptionsInt("-output_every", "Write output every N steps (0: none)", NULL, o->outputEvery, &o->outputEvery, NULL));
  PetscCall(PetscOptionsString("-summary", "Write the JSON run summary to this file", NULL, o->summary, o->summary, sizeof o->summary, NULL));
  PetscOptionsEnd();
  o->advection = scheme == 1 ? AdvectionScheme::RK4 : AdvectionScheme::RK2;
  o->quadrature = quadrature == 1 ? QuadratureKind::Particles : QuadratureKind::Gauss;
  o->gaussProperty = property == 1 ? GaussProperty::Nearest : GaussProperty::Average;
  o->particles = (*scene)->usesParticles() || o->quadrature == QuadratureKind::Particles;
  PetscCall(requireAtLeast(comm, "-mx", o->mx, 1));
  PetscCall(requireAtLeast(comm, "-my", o->my, 1));
  PetscCall(requireAtLeast(comm, "-output_every", o->outputEvery, 0));
  PetscCall(requireAtLeast(comm, "-max_steps", o->run.maxSteps, 0));
  PetscCall(requireAtLeast(comm, "-particles_per_cell_dim", o->layout.perCellDim, 1));
  PetscCall(requireAtLeast(comm, "-particles_min", o->particlesMin, 0));
  PetscCall(requireAtLeast(comm, "-particles_max", o->particlesMax, 0));
  PetscCheck(o->particlesMax == 0 || o->particlesMax >= o->particlesMin, comm, kInputError,
             "options -particles_min/-particles_max: need max >= min, got %" PetscInt_FMT ", %" PetscInt_FMT, o->particlesMin, o->particlesMax);
  PetscCheck(o->layout.jitter >= 0 && o->layout.jitter < 1, comm, kInputError, "option -particles_jitter must lie in [0, 1), got %g", (double)o->layout.jitter);
  PetscCheck(o->dt >= 0 && !PetscIsInfOrNanReal(o->dt), comm, kInputError, "option -dt must be >= 0 and finite, got %g", (double)o->dt);
  PetscCheck(o->courant > 0 && o->courant <= 1, comm, kInputError, "option -courant must lie in (0, 1], got %g", (double)o->courant);
  PetscCall(requirePositive(comm, "-max_time", o->run.maxTime));
  if ((*scene)->elastic()) PetscCall(requirePositive(comm, "-dt_elastic", o->run.dtElastic));
  PetscCall(requirePositive(comm, "-picard_rtol", o->picardRtol));
  PetscCall(requireAtLeast(comm, "-picard_max_it", o->picardMaxIt, 0));
  PetscCall(requirePositive(comm, "-grid_ratio_x", o->grading.ratioX));
  PetscCall(requirePositive(comm, "-grid_ratio_y", o->grading.ratioY));
  PetscCall(requirePositive(comm, "-dt_max", o->run.dtMax));
  if (o->run.closingVelocity > 0)
    PetscCheck(o->run.maxShortening > 0 && o->run.maxShortening < 0.9, comm, kInputError,
               "option -max_shortening must lie in (0, 0.9), got %g", (double)o->run.maxShortening);
  for (const auto &[name, v] : {std::pair{"-x0", box.x0}, {"-x1", box.x1}, {"-y0", box.y0}, {"-y1", box.y1}})
    PetscCall(requireFinite(comm, name, v));
  PetscCheck(box.x1 > box.x0, comm, kInputError, "options -x0/-x1: need x1 > x0, got %g, %g", (double)box.x0, (double)box.x1);
  PetscCheck(box.y1 > box.y0, comm, kInputError, "options -y0/-y1: need y1 > y0, got %g, %g", (double)box.y0, (double)box.y1);
  PetscFunctionReturn(0);
}

// Fills the velocity part of the composite vector from a prescribed field (scenes without a
// Stokes solve); the pressure part is zero.
PetscErrorCode fillPrescribedVelocity(const Mesh &mesh, const Scene &scene, PetscReal time, Vec state) {
  PetscFunctionBeginUser;
  Vec u, p;
  PetscCall(DMCompositeGetAccess(mesh.pack(), state, &u, &p));
  PetscCall(VecZeroEntries(p));
  PetscScalar *a;
  PetscCall(VecGetArray(u, &a));
  PetscInt xs, nx, ys, ny;
  mesh.ownedNodes(&xs, &nx, &ys, &ny);
  const PetscInt dofs = mesh.nodalDofs();
  for (PetscInt j = ys, k = 0; j < ys + ny; ++j)
    for (PetscInt i = xs; i < xs + nx; ++i, ++k) {
      double v[2];
      scene.prescribedVelocity(mesh.nodeCoordinates(mesh.localNodeIndex(i, j)), time, v);
      a[dofs * k] = v[0];
      a[dofs * k + 1] = v[1];
    }
  PetscCall(VecRestoreArray(u, &a));
  PetscCall(DMCompositeRestoreAccess(mesh.pack(), state, &u, &p));
  PetscFunctionReturn(0);
}

// Courant step: the fastest node travels `courant` of the smallest element side.
PetscErrorCode courantStep(const Mesh &mesh, const PetscScalar *localVelocity, PetscReal courant, PetscReal *dt) {
  PetscFunctionBeginUser;
  double local[2] = {0, PETSC_MAX_REAL}, global[2];
  for (PetscInt n = 0; n < mesh.ghostedNodes(); ++n) {
    const PetscScalar *v = &localVelocity[mesh.nodalDofs() * n];
    local[0] = std::max(local[0], (double)std::hypot(PetscRealPart(v[0]), PetscRealPart(v[1])));
  }
  for (PetscInt i = 0; i < mesh.mx(); ++i) local[1] = std::min(local[1], mesh.elementWidth(i));
  for (PetscInt j = 0; j < mesh.my(); ++j) local[1] = std::min(local[1], mesh.elementHeight(j));
  global[1] = local[1];
  PetscCall(MPIU_Allreduce(&local[0], &global[0], 1, MPI_DOUBLE, MPI_MAX, mesh.comm()));
  *dt = global[0] > 0 ? courant * global[1] / global[0] : PETSC_MAX_REAL;
  PetscFunctionReturn(0);
}

PetscErrorCode run(MPI_Comm comm) {
  PetscFunctionBeginUser;
  const double wallStart = MPI_Wtime();
  PetscLogStage stageSetup, stageAssembly, stageSolve, stageParticles, stageOutput;
  PetscCall(PetscLogStageRegister("Setup", &stageSetup));
  PetscCall(PetscLogStageRegister("Assembly", &stageAssembly));
  PetscCall(PetscLogStageRegister("Solve", &stageSolve));
  PetscCall(PetscLogStageRegister("Particles", &stageParticles));
  PetscCall(PetscLogStageRegister("Output", &stageOutput));
  PhaseTimer setupTimer, assemblyTimer, solveTimer, particleTimer, outputTimer, diagnosticsTimer;

  setupTimer.begin();
  PetscCall(PetscLogStagePush(stageSetup));
  RunOptions o;
  std::unique_ptr<Scene> scene;
  PetscCall(readRunOptions(comm, &o, &scene));
  std::unique_ptr<ElementType> element = createElementType(o.element);
  PetscCheck(element, comm, kInputError, "option -element: unknown element type '%s' (available: q1p0)", o.element);
  Mesh mesh;
  // The rotation dof exists only when the scene has couple stresses.
  const bool multiplier = scene->cosserat() && o.penaltyQuadrature == PenaltyQuadrature::OnePoint && o.penaltyForm == PenaltyForm::Mixed;
  PetscCall(mesh.create(comm, *element, o.mx, o.my, o.run.box, scene->cosserat() ? 3 : 2, o.periodicX, o.grading, multiplier ? 1 : 0));
  PetscCall(scene->shapeMesh(mesh));
  PetscCheck(!(o.particles && mesh.deformed()), comm, kInputError,
             "option -quadrature particles: scene %s deforms its mesh, and particles need a tensor-product mesh", scene->name());
  const bool shorteningBox = o.run.closingVelocity > 0;
  PetscCheck(!shorteningBox || !o.periodicX, comm, kInputError, "option -periodic_x: a shortening box needs side walls");
  const double length0 = o.run.box.x1 - o.run.box.x0;
  StokesSystem stokes;
  const bool solves = scene->solvesStokes();
  stokes.setPenaltyQuadrature(o.penaltyQuadrature);
  // Particles as quadrature points put element-scale forcing into the right-hand side: LSC.
  stokes.setSchurPreDefault(o.quadrature == QuadratureKind::Particles ? SchurPre::Lsc : SchurPre::Mass);
  if (solves) PetscCall(stokes.setup(mesh, scene->boundaryConditions(), scene->compressible()));
  Particles particles;
  if (o.particles) {
    std::vector<ParticleField> fields = scene->particleFields();
    if (scene->elastic()) {  // stress history only where the scene is visco-elastic
      fields.push_back({Particles::kStress, 3, PETSC_REAL});
      fields.push_back({Particles::kHistory, 3, PETSC_REAL});
    }
    PetscCall(particles.create(mesh, fields));
    particles.setDirectorFrozen(o.directorFixed);
    PetscCall(particles.populate(o.layout));
    PetscCall(scene->initialiseParticles(particles));
  }
  Vec state;  // the composite (velocity, pressure) the output and the advection read
  if (!solves) PetscCall(DMCreateGlobalVector(mesh.pack(), &state));
  OutputWriter output;
  if (o.outputEvery > 0) PetscCall(output.setup(comm, o.outputDir, scene->name()));
  PetscCall(PetscLogStagePop());
  setupTimer.end();

  const bool elastic = scene->elastic();
  scene->setElasticStep(o.run.dtElastic);
  std::vector<long> iterations, picardIterations;
  PetscReal previousDt = 0;  // time since the previous solve (stress update)
  Vec previous = nullptr;    // last corrector iterate
  if (elastic) PetscCall(DMCreateGlobalVector(mesh.pack(), &previous));
  std::vector<double> residuals, times;
  PetscInt step = 0, lastOutput = -1;
  PetscReal time = 0;
  PetscReal shortening = 0;
  Vec velocityLocal;
  PetscCall(DMGetLocalVector(mesh.nodal(), &velocityLocal));
  for (;;) {
    PetscInt its = 0;
    PetscReal residual = 0;
    if (solves) {
      PetscCheck(!o.particles || particles.weights().minPerElement > 0, comm, kInputError,
                 "step %" PetscInt_FMT ": an element holds no particle; raise -particles_min or -particles_per_cell_dim", step);
      // Visco-elastic: predictor with the spin of the previous velocity (beta = 0), then
      // correctors with the spin of the latest iterate (beta = 1) until |du| / |u| < picard_rtol.
      PetscInt picard = 0;
      for (;; ++picard) {
        if (elastic) {
          const PetscScalar *vl = nullptr;
          if (picard > 0 || step > 0) PetscCall(VecGetArrayRead(velocityLocal, &vl));
          PetscCall(prepareHistory(*scene, particles, vl, o.stressRate, o.run.dtElastic));
          if (vl) PetscCall(VecRestoreArrayRead(velocityLocal, &vl));
        }
        assemblyTimer.begin();
        PetscCall(PetscLogStagePush(stageAssembly));
        if (o.particles) {
          ParticleQuadrature quadrature(particles, *scene, o.quadrature, o.gaussProperty);
          PetscCall(stokes.assemble(quadrature));
        } else {
          PetscCall(stokes.assemble(FunctionQuadrature(mesh, *scene)));
        }
        PetscCall(PetscLogStagePop());
        assemblyTimer.end();
        solveTimer.begin();
        PetscCall(PetscLogStagePush(stageSolve));
        SolveReport report;
        PetscCall(stokes.solve(&report));
        PetscCall(PetscLogStagePop());
        solveTimer.end();
        its += report.iterations;
        residual = report.residual;
        if (!elastic) break;
        Vec u, p;
        PetscCall(DMCompositeGetAccess(mesh.pack(), stokes.solution(), &u, &p));
        PetscCall(DMGlobalToLocal(mesh.nodal(), u, INSERT_VALUES, velocityLocal));
        PetscCall(DMCompositeRestoreAccess(mesh.pack(), stokes.solution(), &u, &p));
        if (o.picardMaxIt == 0) break;  // predictor only: the corotation uses the previous step's spin
        if (picard > 0) {
          PetscReal du, un;
          PetscCall(VecAXPY(previous, -1.0, stokes.solution()));
          PetscCall(VecNorm(previous, NORM_2, &du));
          PetscCall(VecNorm(stokes.solution(), NORM_2, &un));
          if (o.picardMonitor) PetscCall(PetscPrintf(comm, "  corrector %" PetscInt_FMT "  |du|/|u| %.3e\n", picard, (double)(du / un)));
          if (du <= o.picardRtol * un) break;
          PetscCheck(picard < o.picardMaxIt, comm, PETSC_ERR_NOT_CONVERGED,
                     "step %" PetscInt_FMT ": visco-elastic corrector did not converge in %" PetscInt_FMT " iterations (|du|/|u| = %g)",
                     step, o.picardMaxIt, (double)(du / un));
        }
        PetscCall(VecCopy(stokes.solution(), previous));
      }
      iterations.push_back((long)its);
      residuals.push_back((double)residual);
      if (elastic) {
        picardIterations.push_back((long)picard);
        const PetscScalar *vl;
        PetscCall(VecGetArrayRead(velocityLocal, &vl));
        PetscCall(updateStress(*scene, particles, vl, previousDt, o.run.dtElastic));
        PetscCall(VecRestoreArrayRead(velocityLocal, &vl));
      }
      state = stokes.solution();
    } else {
      PetscCall(fillPrescribedVelocity(mesh, *scene, time, state));
    }
    Vec u, p;
    PetscCall(DMCompositeGetAccess(mesh.pack(), state, &u, &p));
    PetscCall(DMGlobalToLocal(mesh.nodal(), u, INSERT_VALUES, velocityLocal));
    PetscCall(DMCompositeRestoreAccess(mesh.pack(), state, &u, &p));
    times.push_back((double)time);
    diagnosticsTimer.begin();
    {
      const PetscScalar *vl;
      PetscCall(VecGetArrayRead(velocityLocal, &vl));
      PetscCall(scene->observe(SceneState{mesh, solves ? &stokes : nullptr, o.particles ? &particles : nullptr, step, time, vl, shortening}));
      PetscCall(VecRestoreArrayRead(velocityLocal, &vl));
    }
    diagnosticsTimer.end();

    const bool last = step >= o.run.maxSteps || time >= o.run.maxTime * (1 - 1e-12) ||
                      (shorteningBox && shortening >= o.run.maxShortening * (1 - 1e-12));
    if (o.outputEvery > 0 && (step % o.outputEvery == 0 || last)) {
      outputTimer.begin();
      PetscCall(PetscLogStagePush(stageOutput));
      PetscCall(output.write(mesh, state, o.particles ? &particles : nullptr, step, time, shortening));
      PetscCall(PetscLogStagePop());
      outputTimer.end();
      lastOutput = step;
    }
    // The time step that follows this solve.
    const PetscReal solveShortening = shortening;
    PetscReal dt = 0;
    if (!last) {
      const PetscScalar *vl;
      PetscCall(VecGetArrayRead(velocityLocal, &vl));
      if (o.dt > 0) dt = o.dt;
      else PetscCall(courantStep(mesh, vl, o.courant, &dt));
      dt = std::min({dt, o.run.dtMax, o.run.maxTime - time});
      if (elastic) dt = std::min(dt, o.run.dtElastic);  // the advection step never exceeds dt_e
      // Land on the final shortening exactly.
      if (shorteningBox) dt = std::min(dt, (o.run.maxShortening - shortening) * length0 / o.run.closingVelocity);
      PetscCheck(dt > 0 && dt < PETSC_MAX_REAL, comm, kInputError,
                 "step %" PetscInt_FMT ": no time step (zero velocity and no -dt or -dt_max)", step);
      particleTimer.begin();
      PetscCall(PetscLogStagePush(stageParticles));
      PetscCall(scene->advance(SceneState{mesh, solves ? &stokes : nullptr, o.particles ? &particles : nullptr, step, time, vl, shortening},
                               dt, o.advection));
      if (o.particles) PetscCall(particles.move(vl, dt, o.advection, step + 1));
      if (shorteningBox) {  // the walls move by V/2 dt each; the mesh follows (same element shares)
        const Box &b = mesh.box();
        const double half = 0.5 * o.run.closingVelocity * dt;
        PetscCall(mesh.remapX(b.x0 + half, b.x1 - half));
        shortening = 1 - (mesh.box().x1 - mesh.box().x0) / length0;
      }
      if (o.particles) {
        PetscCall(particles.relocate(step + 1));
        PetscCall(particles.controlPopulation(o.particlesMin, o.particlesMax, step + 1));
      }
      PetscCall(PetscLogStagePop());
      particleTimer.end();
      PetscCall(VecRestoreArrayRead(velocityLocal, &vl));
    }
    PetscInt nParticles = 0;
    if (o.particles) PetscCall(particles.globalCount(&nParticles));
    char corrector[32] = "";
    if (elastic) PetscCall(PetscSNPrintf(corrector, sizeof corrector, "  picard %ld", picardIterations.back()));
    PetscCall(PetscPrintf(comm, "step %4" PetscInt_FMT "  time %.6e  shortening %.4f  dt %.3e  its %3" PetscInt_FMT
                                "  residual %.3e  particles %" PetscInt_FMT "%s  wall %.2f s\n",
                          step, (double)time, (double)solveShortening, (double)dt, its, (double)residual, nParticles, corrector,
                          MPI_Wtime() - wallStart));
    if (last) break;
    previousDt = dt;
    time += dt;
    ++step;
  }
  (void)lastOutput;

  diagnosticsTimer.begin();
  JsonObject diagnostics;
  {
    const PetscScalar *vl;
    PetscCall(VecGetArrayRead(velocityLocal, &vl));
    const SceneState final{mesh, solves ? &stokes : nullptr, o.particles ? &particles : nullptr, step, time, vl, shortening};
    PetscCall(scene->diagnostics(final, diagnostics));
    PetscCall(VecRestoreArrayRead(velocityLocal, &vl));
  }
  PetscCall(DMRestoreLocalVector(mesh.nodal(), &velocityLocal));
  diagnosticsTimer.end();
  if (o.outputEvery > 0) PetscCall(PetscPrintf(comm, "output: %s\n", output.xdmfPath().c_str()));

  if (o.summary[0]) {
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(comm, &size));
    JsonObject s, wall, weights;
    PetscInt nFinal = 0;
    if (o.particles) PetscCall(particles.globalCount(&nFinal));
    const ParticleCounts &pc = particles.counts();
    s.set("scene", scene->name());
    s.set("element", element->name());
    s.set("ranks", (long)size);
    s.set("mx", (long)o.mx);
    s.set("my", (long)o.my);
    s.set("dofs", (long)(solves ? mesh.globalSize() : 0));
    s.set("steps", (long)step);
    s.set("time", (double)time);
    s.set("shortening", (double)shortening);
    s.set("times", times);
    s.set("particles_initial", (long)pc.initial);
    s.set("particles_final", (long)nFinal);
    s.set("particles_lost", (long)(pc.expected() - nFinal));
    s.set("particles_added", (long)pc.added);
    s.set("particles_removed", (long)pc.removed);
    s.set("particles_clamped", (long)pc.clamped);
    s.set("particles_migrated", (long)pc.migrated);
    if (o.particles) {
      const WeightReport &w = particles.weights();
      weights.set("area_error", (double)w.areaError);
      weights.set("moment_error", (double)w.momentError);
      weights.set("fallback_elements", (long)w.fallbacks);
      weights.set("min_per_element", (long)w.minPerElement);
      weights.set("max_per_element", (long)w.maxPerElement);
      s.set("particle_weights", weights);
    }
    s.set("stokes_iterations", iterations);
    if (elastic) s.set("picard_iterations", picardIterations);
    s.set("stokes_residuals", residuals);
    wall.set("setup", setupTimer.seconds);
    wall.set("assembly", assemblyTimer.seconds);
    wall.set("solve", solveTimer.seconds);
    wall.set("particles", particleTimer.seconds);
    wall.set("diagnostics", diagnosticsTimer.seconds);
    wall.set("output", outputTimer.seconds);
    wall.set("total", MPI_Wtime() - wallStart);
    s.set("wall_seconds", wall);
    s.set("diagnostics", diagnostics);
    s.set("output_xdmf", o.outputEvery > 0 ? output.xdmfPath() : std::string());
    PetscCall(writeFileAtomically(comm, o.summary, s.render() + "\n"));
  }
  if (!solves) PetscCall(VecDestroy(&state));
  PetscCall(VecDestroy(&previous));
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
  PetscErrorCode ierr = run(PETSC_COMM_WORLD);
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
  return ierr ? 1 : 0;
}

} // namespace lamina

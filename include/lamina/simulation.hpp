// The top floor: a Simulation owns the modules (mesh, particles, material model, Stokes
// system, output, scene) and the time loop, and carries the loop's state from step to step, so
// that a checkpoint is everything in here (doc/design.md, "Structure").
#pragma once
#include <petscsnes.h>
#include <memory>
#include <string>
#include <vector>

#include "lamina/grid_scale.hpp"
#include "lamina/material_model.hpp"
#include "lamina/mesh.hpp"
#include "lamina/output.hpp"
#include "lamina/particles.hpp"
#include "lamina/quadrature.hpp"
#include "lamina/scene.hpp"
#include "lamina/stokes.hpp"

namespace lamina {

// Exit status of a run stopped by SIGTERM / SIGUSR1 after writing its checkpoint.
constexpr int kStoppedBySignal = 3;
// Set by the signal handler (the signal number); read collectively once per step.
void requestStop(int signal);

// Time-loop options: -max_steps, -max_time, -dt, -courant, -dt_max, -max_shortening,
// -picard_rtol, -picard_max_it, -picard_monitor, -summary, -checkpoint_every, -checkpoint_wall,
// -restart, -simulation_view, -allow_unused_options.
struct RunOptions {
  SceneDefaults run;  // the scene's run controls, overridden by the options
  PetscReal dt = 0, courant = 0.25;
  PetscInt timeOrder = 1;  // 2: explicit midpoint in time (a second solve at t + dt/2)
  PetscReal picardRtol = 1e-8;
  PetscInt picardMaxIt = 10;
  PetscBool picardMonitor = PETSC_FALSE;
  char summary[PETSC_MAX_PATH_LEN] = "";
  PetscInt checkpointEvery = 0;     // steps (0: off)
  PetscReal checkpointWall = 0;     // minutes of wall time between checkpoints (0: off)
  char restart[PETSC_MAX_PATH_LEN] = "";
  PetscBool view = PETSC_FALSE;
  PetscBool allowUnused = PETSC_FALSE;
  PetscErrorCode setFromOptions(MPI_Comm comm);
};

// What the time loop carries from one step to the next (all of it checkpointed).
struct TimeState {
  PetscInt step = 0;
  PetscReal time = 0, shortening = 0;
  PetscReal previousDt = 0;  // time since the previous solve (the stress update's dt)
  std::vector<long> iterations, picardIterations, nonlinearIterations;
  std::vector<double> residuals, times;
};

class Simulation {
public:
  Simulation() = default;
  Simulation(const Simulation &) = delete;
  Simulation &operator=(const Simulation &) = delete;
  ~Simulation();

  // Reads every module's options (and, with -restart, the checkpoint's options first).
  PetscErrorCode setFromOptions(MPI_Comm comm);
  // Creates the modules; with -restart, reads their state from the checkpoint.
  PetscErrorCode setUp();
  // The time loop to the end of the run (or to a stop signal: *stopped = true).
  PetscErrorCode run(bool *stopped);
  // -help (every option listed, nothing computed) or -list_options (the registry, one per line).
  bool helpOnly() const { return help_ || listOptions_; }
  PetscErrorCode view(PetscViewer viewer) const;
  // After an error in setUp or run, so that no failure leaves a "running" summary. Collective
  // (every rank failed): the series and a "failed" summary with the error as its reason; its own
  // errors are swallowed (the run's error is the one reported) and when the full summary cannot
  // be made, rank 0 writes a minimal one. Not collective (this rank failed alone, the others are
  // in some collective call): this rank writes the minimal summary, without any collective call.
  void recordFailure(PetscErrorCode error, bool collective);

private:
  PetscErrorCode solveStep();
  PetscErrorCode solveOnce(PetscInt *iterations, PetscReal *residual);
  PetscErrorCode createNonlinearSolver();
  PetscErrorCode solveNonlinear(PetscInt *iterations, PetscReal *residual);
  static PetscErrorCode formFunction(SNES snes, Vec x, Vec f, void *ctx);
  static PetscErrorCode formJacobian(SNES snes, Vec x, Mat J, Mat P, void *ctx);
  PetscErrorCode solveMidpoint(PetscReal time);
  PetscErrorCode followLayers();
  PetscErrorCode assemble();
  // Runs body with the assembly's quadrature (particles or the scene's functions) at the current
  // iterate; tangent: the points give Newton's consistent tangent instead of the secant.
  template <int dim> PetscErrorCode withQuadrature(bool tangent, const std::function<PetscErrorCode(const QuadratureSourceT<dim> &)> &body);
  PetscErrorCode updateVelocityLocal(Vec state);
  PetscErrorCode nextTimeStep(PetscReal *dt) const;
  PetscErrorCode advance(PetscReal dt);
  PetscErrorCode move(const AdvanceStep &move, const Box &from);
  PetscErrorCode writeOutput(bool last);
  PetscErrorCode writeSummary(const char *status);
  PetscErrorCode checkpointDue(bool *due, int *signal);
  PetscErrorCode preflight();
  PetscErrorCode commitOutputs();
  std::vector<std::string> namesInOutputDirectory() const;
  std::string nameInOutputDirectory(const std::string &path) const;
  PetscErrorCode writeSeries() const;
  bool checkpointing() const;
  PetscErrorCode writeCheckpoint();
  PetscErrorCode readCheckpoint();
  PetscErrorCode readArchive(const std::string &file);
  PetscErrorCode requireDistinctOutputs() const;
  PetscErrorCode requireFeasibleSize(const FieldLayout &layout) const;
  PetscErrorCode collectLawNeeds(bool monolithicCorotation);
  PetscErrorCode archive(Archive &ar);
  SceneState sceneState(const PetscScalar *velocityLocal) const;
  std::string checkpointPath() const;

  MPI_Comm comm_ = MPI_COMM_NULL;
  bool help_ = false, listOptions_ = false;
  bool solverOptionsChecked_ = false;  // unused -stokes_* options, after the first solve
  double wallStart_ = 0, lastCheckpointWall_ = 0;
  RunOptions options_;
  MeshOptions meshOptions_;
  ParticleOptions particleOptions_;
  QuadratureOptions quadratureOptions_;
  StokesOptions stokesOptions_;
  OutputOptions outputOptions_;
  std::unique_ptr<Scene> scene_;
  SceneNeeds needs_;
  LawNeeds laws_;  // what the materials' laws need (collectLawNeeds)
  bool particles_ = false;  // material points exist (the scene's or the quadrature's)
  std::unique_ptr<ElementType> element_;
  std::unique_ptr<ElementTypeT<3>> element3_;  // a 3-D run's (-mz > 0)
  int dim_ = 2;
  // What a 3-D run cannot do yet (particles, memory, couple stresses, nonlinear laws, restart):
  // one line naming the option.
  PetscErrorCode requireSupported3d() const;
  Mesh mesh_;
  Mesh::Quality meshQuality_;  // the worst the layer-following mesh has been
  MaterialModel model_;
  GridScaleMonitor gridScale_;
  ElasticLoadMonitor elasticLoad_;
  StokesSystem stokes_;
  Particles swarm_;
  OutputWriter output_;
  TimeState t_;
  double length0_ = 0;  // initial box length (shortening box)
  Vec state_ = nullptr;         // the (velocity, pressure) the output and advection read
  Vec prescribed_ = nullptr;    // scenes without a Stokes solve: the prescribed field
  Vec previous_ = nullptr;      // visco-elastic corrector: the last iterate
  Vec velocityLocal_ = nullptr; // ghosted nodal velocity of the latest solve
  // Power law: the nonlinear solve (SNES around the Stokes KSP) and the iterate whose strain
  // rate the assembly's points carry (strainRates_: off for the reference-viscosity start).
  SNES snes_ = nullptr;
  Vec snesResidual_ = nullptr;
  std::string givenOptions_;  // the options database at set-up (written to checkpoints)
  bool strainRates_ = false;
  Vec assembledAt_ = nullptr;  // the iterate the matrix was last assembled at
  std::string runId_;  // this run's id (a restart: its checkpoint's)
  mutable bool dtCapWarned_ = false;
  bool runningSaid_ = false;  // a "running" summary has been written
  mutable double memoryEstimate_ = 0;  // bytes per rank (requireFeasibleSize)  // a -dt above a cap is said once
  bool summaryChecked_ = false;  // preflight has passed: the summary path may take this run's summary
  bool committed_ = false;       // every check that can refuse the run has passed: it writes
  std::string failureReason_;
  Mat jacobian_ = nullptr;     // -nonlinear_jacobian newton: the consistent tangent (the Picard operator preconditions it)
  PetscReal newtonSwitch_ = 1e-2;  // -nonlinear_newton_switch: the relative |F| below which Newton takes over from Picard
  bool newton_ = false;
  std::string newtonLineSearch_;  // the Newton phase's (the Picard phase takes full steps)
  struct NonlinearProgress {
    SNESConvergedReason reason = SNES_CONVERGED_ITERATING;
    PetscReal norm = 0, initialNorm = 0;
    PetscInt iterations = 0, linear = 0;
  };
  PetscErrorCode nonlinearPhase(bool tangent, PetscReal atol, PetscReal rtol, NonlinearProgress *progress);
  struct Phase {
    double seconds = 0, start = 0;
    void begin() { start = MPI_Wtime(); }
    void end() { seconds += MPI_Wtime() - start; }
  } setupTime_, assemblyTime_, solveTime_, particleTime_, outputTime_, diagnosticsTime_, checkpointTime_;
  PetscLogStage stageSetup_ = 0, stageAssembly_ = 0, stageSolve_ = 0, stageParticles_ = 0, stageOutput_ = 0, stageCheckpoint_ = 0;
};

} // namespace lamina

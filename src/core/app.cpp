#include "lamina/app.hpp"

#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "lamina/options.hpp"
#include "lamina/output.hpp"
#include "lamina/scene.hpp"
#include "lamina/stokes.hpp"
#include "lamina/summary.hpp"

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
  Box box;
  PetscBool help = PETSC_FALSE;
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
  o->box = (*scene)->defaultBox();
  PetscOptionsBegin(comm, NULL, "Lamina mesh and output options", NULL);
  PetscCall(PetscOptionsInt("-mx", "Elements in x", NULL, o->mx, &o->mx, NULL));
  PetscCall(PetscOptionsInt("-my", "Elements in y", NULL, o->my, &o->my, NULL));
  PetscCall(PetscOptionsReal("-x0", "Box left", NULL, o->box.x0, &o->box.x0, NULL));
  PetscCall(PetscOptionsReal("-x1", "Box right", NULL, o->box.x1, &o->box.x1, NULL));
  PetscCall(PetscOptionsReal("-y0", "Box bottom", NULL, o->box.y0, &o->box.y0, NULL));
  PetscCall(PetscOptionsReal("-y1", "Box top", NULL, o->box.y1, &o->box.y1, NULL));
  PetscCall(PetscOptionsString("-element", "Element type (q1p0)", NULL, o->element, o->element, sizeof o->element, NULL));
  PetscCall(PetscOptionsString("-output_dir", "Directory for HDF5 + XDMF output", NULL, o->outputDir, o->outputDir, sizeof o->outputDir, NULL));
  PetscCall(PetscOptionsInt("-output_every", "Write output every N steps (0: none)", NULL, o->outputEvery, &o->outputEvery, NULL));
  PetscCall(PetscOptionsString("-summary", "Write the JSON run summary to this file", NULL, o->summary, o->summary, sizeof o->summary, NULL));
  PetscOptionsEnd();
  PetscCall(requireAtLeast(comm, "-mx", o->mx, 1));
  PetscCall(requireAtLeast(comm, "-my", o->my, 1));
  PetscCall(requireAtLeast(comm, "-output_every", o->outputEvery, 0));
  for (const auto &[name, v] : {std::pair{"-x0", o->box.x0}, {"-x1", o->box.x1}, {"-y0", o->box.y0}, {"-y1", o->box.y1}})
    PetscCall(requireFinite(comm, name, v));
  PetscCheck(o->box.x1 > o->box.x0, comm, kInputError, "options -x0/-x1: need x1 > x0, got %g, %g", (double)o->box.x0, (double)o->box.x1);
  PetscCheck(o->box.y1 > o->box.y0, comm, kInputError, "options -y0/-y1: need y1 > y0, got %g, %g", (double)o->box.y0, (double)o->box.y1);
  PetscFunctionReturn(0);
}

PetscErrorCode run(MPI_Comm comm) {
  PetscFunctionBeginUser;
  const double wallStart = MPI_Wtime();
  PetscLogStage stageSetup, stageAssembly, stageSolve, stageOutput;
  PetscCall(PetscLogStageRegister("Setup", &stageSetup));
  PetscCall(PetscLogStageRegister("Assembly", &stageAssembly));
  PetscCall(PetscLogStageRegister("Solve", &stageSolve));
  PetscCall(PetscLogStageRegister("Output", &stageOutput));
  PhaseTimer setupTimer, assemblyTimer, solveTimer, outputTimer, diagnosticsTimer;

  setupTimer.begin();
  PetscCall(PetscLogStagePush(stageSetup));
  RunOptions o;
  std::unique_ptr<Scene> scene;
  PetscCall(readRunOptions(comm, &o, &scene));
  std::unique_ptr<ElementType> element = createElementType(o.element);
  PetscCheck(element, comm, kInputError, "option -element: unknown element type '%s' (available: q1p0)", o.element);
  Mesh mesh;
  PetscCall(mesh.create(comm, *element, o.mx, o.my, o.box, 2));
  StokesSystem stokes;
  PetscCall(stokes.setup(mesh, scene->boundaryConditions()));
  OutputWriter output;
  if (o.outputEvery > 0) PetscCall(output.setup(comm, o.outputDir, scene->name()));
  PetscCall(PetscLogStagePop());
  setupTimer.end();

  assemblyTimer.begin();
  PetscCall(PetscLogStagePush(stageAssembly));
  PetscCall(stokes.assemble([&scene](const double x[2], Coefficient &c) { scene->coefficient(x, c); }));
  PetscCall(PetscLogStagePop());
  assemblyTimer.end();

  solveTimer.begin();
  PetscCall(PetscLogStagePush(stageSolve));
  SolveReport report;
  PetscCall(stokes.solve(&report));
  PetscCall(PetscLogStagePop());
  solveTimer.end();
  const PetscInt step = 0;
  const PetscReal time = 0, dt = 0, shortening = 0;
  PetscCall(PetscPrintf(comm, "step %4" PetscInt_FMT "  time %.6e  shortening %.4f  dt %.3e  its %3" PetscInt_FMT
                              "  residual %.3e  particles %d  wall %.2f s\n",
                        step, (double)time, (double)shortening, (double)dt, report.iterations,
                        (double)report.residual, 0, MPI_Wtime() - wallStart));

  diagnosticsTimer.begin();
  JsonObject diagnostics;
  PetscCall(scene->diagnostics(stokes, diagnostics));
  diagnosticsTimer.end();

  if (o.outputEvery > 0) {
    outputTimer.begin();
    PetscCall(PetscLogStagePush(stageOutput));
    PetscCall(output.write(stokes, step, time, shortening));
    PetscCall(PetscLogStagePop());
    outputTimer.end();
    PetscCall(PetscPrintf(comm, "output: %s\n", output.xdmfPath().c_str()));
  }

  if (o.summary[0]) {
    PetscMPIInt size;
    PetscCallMPI(MPI_Comm_size(comm, &size));
    JsonObject s, wall;
    s.set("scene", scene->name());
    s.set("element", element->name());
    s.set("ranks", (long)size);
    s.set("mx", (long)o.mx);
    s.set("my", (long)o.my);
    s.set("dofs", (long)mesh.globalSize());
    s.set("steps", 1L);
    s.set("time", (double)time);
    s.set("particles_initial", 0L);
    s.set("particles_final", 0L);
    s.set("particles_lost", 0L);
    s.set("stokes_iterations", std::vector<long>{(long)report.iterations});
    s.set("stokes_residuals", std::vector<double>{(double)report.residual});
    wall.set("setup", setupTimer.seconds);
    wall.set("assembly", assemblyTimer.seconds);
    wall.set("solve", solveTimer.seconds);
    wall.set("diagnostics", diagnosticsTimer.seconds);
    wall.set("output", outputTimer.seconds);
    wall.set("total", MPI_Wtime() - wallStart);
    s.set("wall_seconds", wall);
    s.set("diagnostics", diagnostics);
    s.set("output_xdmf", o.outputEvery > 0 ? output.xdmfPath() : std::string());
    PetscCall(writeFileAtomically(comm, o.summary, s.render() + "\n"));
  }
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
    MPI_Finalize();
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

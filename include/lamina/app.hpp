// The program entry: main calls runApplication (MPI/PETSc start-up, the error handler, stop
// signals, the exit status; src/simulation/app.cpp).
#pragma once
namespace lamina {
// The whole program: options, scene, mesh, solve, output, summary. Returns the exit code.
int runApplication(int argc, char **argv);
} // namespace lamina

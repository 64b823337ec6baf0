#pragma once
namespace lamina {
// The whole program: options, scene, mesh, solve, output, summary. Returns the exit code.
int runApplication(int argc, char **argv);
} // namespace lamina

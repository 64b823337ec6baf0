// Passive tracer lines (fold interfaces, the layer mid-line). Every rank holds every point (a
// few thousand): each stage's velocity comes from the rank owning the point's element and is
// shared by one sum-reduction, so the lines are identical on any number of ranks and need no
// migration. They move with the same Runge-Kutta scheme as the particles.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "lamina/archive.hpp"
#include "lamina/particles.hpp"

namespace lamina {

struct TracerLine {
  std::string name;
  std::vector<double> x, y;
};

class TracerLines {
public:
  // n points, evenly spaced in x over [x0, x1], at height y(x).
  void add(const std::string &name, double x0, double x1, PetscInt n, const std::function<double(double)> &y);
  // Moves every point through the nodal velocity field as `move` says (a predictor saves the
  // start, a corrector moves from it: include/lamina/particles.hpp); points pushed past a wall
  // of `box` (the walls after this move) are put back on it.
  PetscErrorCode advect(const Mesh &mesh, const PetscScalar *localVelocity, const AdvanceStep &move, const Box &box);
  // Velocity at every point (sum-reduced over the ranks).
  PetscErrorCode velocity(const Mesh &mesh, const PetscScalar *localVelocity, const std::vector<double> &points,
                          std::vector<double> *v) const;
  const std::vector<TracerLine> &lines() const { return lines_; }
  // Every line's name and points, under `group` (checkpoint and restart).
  PetscErrorCode archive(Archive &ar, const std::string &group);

private:
  std::vector<TracerLine> lines_;
  std::vector<double> start_;  // every point at the start of a split step
};

// Cosine spectrum of a line over the box [x0, x1]: a_m = (2/L) int (y - mean) cos(m pi (x - x0)/L) dx
// for m = 1..modes (trapezoid rule on the points in x order), so a mode seeded as cos(q x) on
// the initial length keeps its index m = q L0 / pi as the box shortens.
std::vector<double> cosineSpectrum(const TracerLine &line, double x0, double x1, int modes);
// Half the peak-to-peak height of a line.
double lineAmplitude(const TracerLine &line);

} // namespace lamina

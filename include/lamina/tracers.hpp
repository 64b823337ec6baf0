// Passive tracer lines (fold interfaces, the layer mid-line) and, in 3-D, tracer surfaces. Every
// rank holds every point (a few thousand): each stage's velocity comes from the rank owning the
// point's element and is shared by one sum-reduction, so the lines are identical on any number
// of ranks and need no migration. They move with the same Runge-Kutta scheme as the particles.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "lamina/archive.hpp"
#include "lamina/particles.hpp"

namespace lamina {

// A line (2-D: x and the height y) or a surface (3-D: x, y and the height z; nx points along x,
// x fastest).
struct TracerLine {
  std::string name;
  std::vector<double> x, y, z;
  PetscInt nx = 0;  // surfaces: points along x
  bool surface() const { return !z.empty(); }
  const std::vector<double> &height() const { return surface() ? z : y; }
  int dim() const { return surface() ? 3 : 2; }
};

class TracerLines {
public:
  // n points, evenly spaced in x over [x0, x1], at height y(x).
  void add(const std::string &name, double x0, double x1, PetscInt n, const std::function<double(double)> &y);
  // An nx x ny grid of points over [x0, x1] x [y0, y1], at height z(x, y) (3-D).
  void addSurface(const std::string &name, double x0, double x1, PetscInt nx, double y0, double y1, PetscInt ny,
                  const std::function<double(double, double)> &z);
  // Moves every point through the nodal velocity field as `move` says (a predictor saves the
  // start, a corrector moves from it: include/lamina/particles.hpp); points pushed past a wall
  // of `box` (the walls after this move) are put back on it.
  PetscErrorCode advect(const Mesh &mesh, const PetscScalar *localVelocity, const AdvanceStep &move, const Box &box);
  // Velocity at every point (points and velocities with mesh.dim() components; sum-reduced over
  // the ranks).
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
// Cosine spectrum of a surface over [x0, x1] x [y0, y1]:
// a_mn = c_n (2/L) int int (z - mean) cos(m pi (x - x0)/L) cos(n pi (y - y0)/W) dx dy / W,
// c_0 = 1, c_n = 2, for m = 1..modesX (fastest) and n = 0..modesY: each row of points by the
// trapezoid in x, then the rows by the trapezoid in their mean y.
std::vector<double> cosineSpectrum2(const TracerLine &surface, const Box &box, int modesX, int modesY);
// Half the peak-to-peak height of a line or surface.
double lineAmplitude(const TracerLine &line);

} // namespace lamina

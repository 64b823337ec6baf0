#include "lamina/tracers.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lamina {

void TracerLines::add(const std::string &name, double x0, double x1, PetscInt n, const std::function<double(double)> &y) {
  TracerLine line{name, {}, {}};
  for (PetscInt i = 0; i < n; ++i) {
    const double x = x0 + (x1 - x0) * i / (n - 1);
    line.x.push_back(x);
    line.y.push_back(y(x));
  }
  lines_.push_back(line);
}

PetscErrorCode TracerLines::velocity(const Mesh &mesh, const PetscScalar *localVelocity, const std::vector<double> &points,
                                     std::vector<double> *v) const {
  PetscFunctionBeginUser;
  PetscMPIInt me;
  PetscCallMPI(MPI_Comm_rank(mesh.comm(), &me));
  const Box &box = mesh.box();
  const size_t n = points.size() / 2;
  std::vector<double> local(2 * n, 0.0);
  for (size_t k = 0; k < n; ++k) {
    double p[2] = {std::clamp(points[2 * k], box.x0, box.x1), std::clamp(points[2 * k + 1], box.y0, box.y1)}, xi[2];
    PetscInt ei, ej;
    if (!mesh.locate(p, &ei, &ej, xi) || mesh.elementOwner(ei, ej) != me) continue;  // one owner per point
    PetscCheck(interpolateVelocity(mesh, localVelocity, p, &local[2 * k]), PETSC_COMM_SELF, PETSC_ERR_PLIB,
               "tracer point outside its owner's halo");
  }
  v->resize(2 * n);
  PetscCall(MPIU_Allreduce(local.data(), v->data(), (PetscMPIInt)(2 * n), MPI_DOUBLE, MPI_SUM, mesh.comm()));
  PetscFunctionReturn(0);
}

PetscErrorCode TracerLines::advect(const Mesh &mesh, const PetscScalar *localVelocity, const AdvanceStep &move, const Box &box) {
  PetscFunctionBeginUser;
  std::vector<double> x0;
  for (const TracerLine &l : lines_)
    for (size_t i = 0; i < l.x.size(); ++i) x0.push_back(l.x[i]), x0.push_back(l.y[i]);
  const double dt = move.dt;
  std::vector<double> k(x0.size(), 0.0), dx(x0.size(), 0.0);
  if (move.stage == AdvanceStage::Corrector) {  // from the start, with the midpoint's velocity
    PetscCheck(start_.size() == x0.size(), mesh.comm(), PETSC_ERR_PLIB, "tracer corrector without a predictor");
    PetscCall(velocity(mesh, localVelocity, x0, &k));
    for (size_t i = 0; i < x0.size(); ++i) dx[i] = start_[i] + dt * k[i] - x0[i];
  } else {
    if (move.stage == AdvanceStage::Predictor) start_ = x0;
    const RungeKutta rk = rungeKutta(move.scheme);  // the particles' scheme
    std::vector<double> stage(x0.size());
    for (int s = 0; s < rk.stages; ++s) {
      for (size_t i = 0; i < x0.size(); ++i) stage[i] = x0[i] + rk.a[s] * dt * k[i];
      PetscCall(velocity(mesh, localVelocity, stage, &k));
      for (size_t i = 0; i < x0.size(); ++i) dx[i] += rk.b[s] * dt * k[i];
    }
  }
  size_t i = 0;
  for (TracerLine &l : lines_)
    for (size_t j = 0; j < l.x.size(); ++j, i += 2) {
      l.x[j] = std::clamp(x0[i] + dx[i], box.x0, box.x1);
      l.y[j] = std::clamp(x0[i + 1] + dx[i + 1], box.y0, box.y1);
    }
  PetscFunctionReturn(0);
}

std::vector<double> cosineSpectrum(const TracerLine &line, double x0, double x1, int modes) {
  std::vector<size_t> order(line.x.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](size_t a, size_t b) { return line.x[a] < line.x[b]; });
  const double L = x1 - x0;
  // Mean height over the length (trapezoid), removed so the spectrum is the deflection's.
  double mean = 0;
  for (size_t k = 1; k < order.size(); ++k) {
    const size_t i = order[k - 1], j = order[k];
    mean += 0.5 * (line.y[i] + line.y[j]) * (line.x[j] - line.x[i]);
  }
  mean /= L;
  std::vector<double> a(modes, 0.0);
  for (int m = 1; m <= modes; ++m) {
    const double q = m * M_PI / L;
    double sum = 0;
    for (size_t k = 1; k < order.size(); ++k) {
      const size_t i = order[k - 1], j = order[k];
      const double fi = (line.y[i] - mean) * std::cos(q * (line.x[i] - x0)), fj = (line.y[j] - mean) * std::cos(q * (line.x[j] - x0));
      sum += 0.5 * (fi + fj) * (line.x[j] - line.x[i]);
    }
    a[m - 1] = 2 * sum / L;
  }
  return a;
}

double lineAmplitude(const TracerLine &line) {
  const auto [lo, hi] = std::minmax_element(line.y.begin(), line.y.end());
  return 0.5 * (*hi - *lo);
}

PetscErrorCode TracerLines::archive(Archive &ar, const std::string &group) {
  PetscFunctionBeginUser;
  PetscInt n = (PetscInt)lines_.size();
  PetscCall(ar.integer(group + "/count", &n));
  if (ar.reading()) lines_.assign(n, TracerLine{});
  for (PetscInt l = 0; l < n; ++l) {
    const std::string g = group + "/" + std::to_string(l);
    PetscCall(ar.text(g + "/name", &lines_[l].name));
    PetscCall(ar.reals(g + "/x", &lines_[l].x, true));
    PetscCall(ar.reals(g + "/y", &lines_[l].y, true));
  }
  PetscFunctionReturn(0);
}

} // namespace lamina

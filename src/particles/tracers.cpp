#include "lamina/tracers.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace lamina {

void TracerLines::add(const std::string &name, double x0, double x1, PetscInt n, const std::function<double(double)> &y) {
  TracerLine line{name, {}, {}, {}, n};
  for (PetscInt i = 0; i < n; ++i) {
    const double x = x0 + (x1 - x0) * i / (n - 1);
    line.x.push_back(x);
    line.y.push_back(y(x));
  }
  lines_.push_back(line);
}

void TracerLines::addSurface(const std::string &name, double x0, double x1, PetscInt nx, double y0, double y1, PetscInt ny,
                             const std::function<double(double, double)> &z) {
  TracerLine s{name, {}, {}, {}, nx};
  for (PetscInt j = 0; j < ny; ++j)
    for (PetscInt i = 0; i < nx; ++i) {
      const double x = x0 + (x1 - x0) * i / (nx - 1), y = y0 + (y1 - y0) * j / (ny - 1);
      s.x.push_back(x), s.y.push_back(y), s.z.push_back(z(x, y));
    }
  lines_.push_back(s);
}

PetscErrorCode TracerLines::velocity(const Mesh &mesh, const PetscScalar *localVelocity, const std::vector<double> &points,
                                     std::vector<double> *v) const {
  PetscFunctionBeginUser;
  PetscMPIInt me;
  PetscCallMPI(MPI_Comm_rank(mesh.comm(), &me));
  const Box &box = mesh.box();
  const int dim = mesh.dim();
  const size_t n = points.size() / dim;
  std::vector<double> local(dim * n, 0.0);
  for (size_t k = 0; k < n; ++k) {
    double p[3], xi[3];
    for (int a = 0; a < dim; ++a) p[a] = std::clamp(points[dim * k + a], box.lo(a), box.hi(a));
    PetscInt e[3];
    if (!mesh.locate(p, e, xi) || mesh.elementOwner(e) != me) continue;  // one owner per point
    const bool inHalo = dim == 2 ? interpolateVelocity(mesh, localVelocity, p, &local[2 * k]) : interpolateVelocity(mesh, localVelocity, p, &local[3 * k], static_cast<double (*)[3]>(nullptr));
    PetscCheck(inHalo, PETSC_COMM_SELF, PETSC_ERR_PLIB, "tracer point outside its owner's halo");
  }
  v->resize(dim * n);
  PetscCall(MPIU_Allreduce(local.data(), v->data(), (PetscMPIInt)(dim * n), MPI_DOUBLE, MPI_SUM, mesh.comm()));
  PetscFunctionReturn(0);
}

PetscErrorCode TracerLines::advect(const Mesh &mesh, const PetscScalar *localVelocity, const AdvanceStep &move, const Box &box) {
  PetscFunctionBeginUser;
  const int dim = mesh.dim();
  std::vector<double> x0;
  for (const TracerLine &l : lines_)
    for (size_t i = 0; i < l.x.size(); ++i) {
      x0.push_back(l.x[i]), x0.push_back(l.y[i]);
      if (dim == 3) x0.push_back(l.z[i]);
    }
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
    for (size_t j = 0; j < l.x.size(); ++j, i += dim) {
      l.x[j] = std::clamp(x0[i] + dx[i], box.x0, box.x1);
      l.y[j] = std::clamp(x0[i + 1] + dx[i + 1], box.y0, box.y1);
      if (dim == 3) l.z[j] = std::clamp(x0[i + 2] + dx[i + 2], box.z0, box.z1);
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

std::vector<double> cosineSpectrum2(const TracerLine &surface, const Box &box, int modesX, int modesY) {
  const PetscInt nx = surface.nx, ny = (PetscInt)surface.x.size() / nx;
  const double L = box.x1 - box.x0, W = box.y1 - box.y0;
  // One row of points by the trapezoid in x (sorted), then over the rows in their mean y.
  const auto rowIntegral = [&](PetscInt j, const std::function<double(double, double)> &f) {
    std::vector<PetscInt> order(nx);
    std::iota(order.begin(), order.end(), j * nx);
    std::sort(order.begin(), order.end(), [&](PetscInt a, PetscInt b) { return surface.x[a] < surface.x[b]; });
    double sum = 0;
    for (PetscInt k = 1; k < nx; ++k) {
      const PetscInt a = order[k - 1], b = order[k];
      sum += 0.5 * (f(surface.x[a], surface.z[a]) + f(surface.x[b], surface.z[b])) * (surface.x[b] - surface.x[a]);
    }
    return sum;
  };
  std::vector<double> rowY(ny, 0.0);
  for (PetscInt j = 0; j < ny; ++j) {
    for (PetscInt i = 0; i < nx; ++i) rowY[j] += surface.y[j * nx + i] / nx;
  }
  const auto integral = [&](const std::function<double(double, double)> &f, const std::function<double(double)> &g) {
    double sum = 0;
    for (PetscInt j = 1; j < ny; ++j) sum += 0.5 * (rowIntegral(j - 1, f) * g(rowY[j - 1]) + rowIntegral(j, f) * g(rowY[j])) * (rowY[j] - rowY[j - 1]);
    return sum;
  };
  const double mean = integral([](double, double z) { return z; }, [](double) { return 1.0; }) / (L * W);
  std::vector<double> a((modesY + 1) * modesX, 0.0);
  for (int n = 0; n <= modesY; ++n)
    for (int m = 1; m <= modesX; ++m) {
      const double qx = m * M_PI / L, qy = n * M_PI / W;
      const double s = integral([&](double x, double z) { return (z - mean) * std::cos(qx * (x - box.x0)); }, [&](double y) { return std::cos(qy * (y - box.y0)); });
      a[n * modesX + m - 1] = (n == 0 ? 1.0 : 2.0) * 2 * s / (L * W);
    }
  return a;
}

double lineAmplitude(const TracerLine &line) {
  const auto [lo, hi] = std::minmax_element(line.height().begin(), line.height().end());
  return 0.5 * (*hi - *lo);
}

PetscErrorCode TracerLines::archive(Archive &ar, const std::string &group) {
  PetscFunctionBeginUser;
  PetscInt n = (PetscInt)lines_.size();
  PetscCall(ar.count(group + "/count", &n, 1000));
  if (ar.reading()) lines_.assign(n, TracerLine{});
  for (PetscInt l = 0; l < n; ++l) {
    const std::string g = group + "/" + std::to_string(l);
    PetscCall(ar.text(g + "/name", &lines_[l].name));
    PetscCall(ar.reals(g + "/x", &lines_[l].x, true));
    PetscCall(ar.reals(g + "/y", &lines_[l].y, true));
    bool surface = lines_[l].surface();  // 3-D: the heights and the points along x
    if (ar.reading()) PetscCall(ar.has(g + "/z", &surface));
    if (surface) {
      PetscCall(ar.reals(g + "/z", &lines_[l].z, true));
      PetscCall(ar.integer(g + "/nx", &lines_[l].nx));
    }
  }
  PetscFunctionReturn(0);
}

} // namespace lamina

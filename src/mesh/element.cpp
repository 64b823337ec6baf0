#include "lamina/element.hpp"

#include <cmath>
#include <stdexcept>

namespace lamina {

template <int dim> std::vector<ReferencePointT<dim>> gaussRule(int n) {
  // Gauss-Legendre abscissae and weights on [-1, 1].
  static const std::vector<std::vector<std::pair<double, double>>> line = {
      {{0.0, 2.0}},
      {{-1.0 / std::sqrt(3.0), 1.0}, {1.0 / std::sqrt(3.0), 1.0}},
      {{-std::sqrt(0.6), 5.0 / 9.0}, {0.0, 8.0 / 9.0}, {std::sqrt(0.6), 5.0 / 9.0}},
      {{-0.8611363115940526, 0.3478548451374538},
       {-0.3399810435848563, 0.6521451548625461},
       {0.3399810435848563, 0.6521451548625461},
       {0.8611363115940526, 0.3478548451374538}},
      {{-0.9061798459386640, 0.2369268850561891},
       {-0.5384693101056831, 0.4786286704993665},
       {0.0, 0.5688888888888889},
       {0.5384693101056831, 0.4786286704993665},
       {0.9061798459386640, 0.2369268850561891}}};
  if (n < 1 || n > 5) throw std::invalid_argument("gaussRule: n must be 1..5");
  const auto &points = line[n - 1];
  int count = 1;
  for (int d = 0; d < dim; ++d) count *= n;
  std::vector<ReferencePointT<dim>> rule;
  for (int k = 0; k < count; ++k) {  // x fastest
    ReferencePointT<dim> r;
    int rest = k;
    r.weight = points[rest % n].second;
    for (int d = 0; d < dim; ++d, rest /= n) {
      r.xi[d] = points[rest % n].first;
      if (d > 0) r.weight *= points[rest % n].second;
    }
    rule.push_back(r);
  }
  return rule;
}

namespace {

// Multilinear velocity (bilinear, trilinear), constant pressure.
template <int dim> class Q1P0 final : public ElementTypeT<dim> {
public:
  const char *name() const override { return "q1p0"; }
  int order() const override { return 1; }
  int pressureDofsPerElement() const override { return 1; }
  void shape(const double xi[dim], double N[], double dN[][dim]) const override {
    double s[dim][2];
    for (int d = 0; d < dim; ++d) s[d][0] = 0.5 * (1 - xi[d]), s[d][1] = 0.5 * (1 + xi[d]);
    const double ds[2] = {-0.5, 0.5};
    for (int k = 0; k < (1 << dim); ++k) {  // node k: corner (k & 1, (k >> 1) & 1, (k >> 2) & 1)
      double value = s[0][k & 1];
      for (int d = 1; d < dim; ++d) value *= s[d][(k >> d) & 1];
      N[k] = value;
      for (int e = 0; e < dim; ++e) {
        double g = e == 0 ? ds[k & 1] : s[0][k & 1];
        for (int d = 1; d < dim; ++d) g *= e == d ? ds[(k >> d) & 1] : s[d][(k >> d) & 1];
        dN[k][e] = g;
      }
    }
  }
  void pressureBasis(const double[dim], double Np[]) const override { Np[0] = 1.0; }
  const std::vector<ReferencePointT<dim>> &assemblyRule() const override { return gauss2_; }
  const std::vector<ReferencePointT<dim>> &errorRule() const override { return gauss3_; }

private:
  std::vector<ReferencePointT<dim>> gauss2_ = gaussRule<dim>(2);
  std::vector<ReferencePointT<dim>> gauss3_ = gaussRule<dim>(3);
};

// Triquadratic (biquadratic) velocity on the 3^dim Lagrange nodes at -1, 0, 1 per axis (x
// fastest), and a discontinuous linear pressure 1, xi, eta (, zeta) in the reference
// coordinates: the inf-sup stable Q2-P1disc of pTatin3d and ASPECT. The mapped P1 equals the
// physical one on the affine elements of a tensor-product mesh; on a deformed (non-affine) mesh
// it keeps only first order in the pressure (Arnold, Boffi & Falk 2002).
template <int dim> class Q2P1 final : public ElementTypeT<dim> {
public:
  const char *name() const override { return "q2p1"; }
  int order() const override { return 2; }
  int pressureDofsPerElement() const override { return dim + 1; }
  void shape(const double xi[dim], double N[], double dN[][dim]) const override {
    double s[dim][3], ds[dim][3];
    for (int d = 0; d < dim; ++d) {
      const double x = xi[d];
      s[d][0] = 0.5 * x * (x - 1), s[d][1] = 1 - x * x, s[d][2] = 0.5 * x * (x + 1);
      ds[d][0] = x - 0.5, ds[d][1] = -2 * x, ds[d][2] = x + 0.5;
    }
    const int count = dim == 2 ? 9 : 27;
    for (int k = 0; k < count; ++k) {
      const int node[3] = {k % 3, (k / 3) % 3, k / 9};
      double value = 1;
      for (int d = 0; d < dim; ++d) value *= s[d][node[d]];
      N[k] = value;
      for (int e = 0; e < dim; ++e) {
        double g = 1;
        for (int d = 0; d < dim; ++d) g *= e == d ? ds[d][node[d]] : s[d][node[d]];
        dN[k][e] = g;
      }
    }
  }
  void pressureBasis(const double xi[dim], double Np[]) const override {
    Np[0] = 1.0;
    for (int d = 0; d < dim; ++d) Np[d + 1] = xi[d];
  }
  const std::vector<ReferencePointT<dim>> &assemblyRule() const override { return gauss3_; }
  const std::vector<ReferencePointT<dim>> &errorRule() const override { return gauss4_; }

private:
  std::vector<ReferencePointT<dim>> gauss3_ = gaussRule<dim>(3);
  std::vector<ReferencePointT<dim>> gauss4_ = gaussRule<dim>(4);
};

} // namespace

template <int dim> std::unique_ptr<ElementTypeT<dim>> createElementType(const std::string &name) {
  if (name == "q1p0") return std::make_unique<Q1P0<dim>>();
  if (name == "q2p1") return std::make_unique<Q2P1<dim>>();
  return nullptr;
}

template std::vector<ReferencePointT<2>> gaussRule<2>(int);
template std::vector<ReferencePointT<3>> gaussRule<3>(int);
template std::unique_ptr<ElementTypeT<2>> createElementType<2>(const std::string &);
template std::unique_ptr<ElementTypeT<3>> createElementType<3>(const std::string &);

} // namespace lamina

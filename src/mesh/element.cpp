#include "lamina/element.hpp"

#include <cmath>
#include <stdexcept>

namespace lamina {

std::vector<ReferencePoint> gaussRule(int n) {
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
  std::vector<ReferencePoint> rule;
  for (const auto &[eta, wy] : line[n - 1])
    for (const auto &[xi, wx] : line[n - 1]) rule.push_back({{xi, eta}, wx * wy});
  return rule;
}

namespace {

// Bilinear velocity, constant pressure.
class Q1P0 final : public ElementType {
public:
  const char *name() const override { return "q1p0"; }
  int order() const override { return 1; }
  int pressureDofsPerElement() const override { return 1; }
  void shape(const double xi[2], double N[], double dN[][2]) const override {
    const double sx[2] = {0.5 * (1 - xi[0]), 0.5 * (1 + xi[0])};
    const double sy[2] = {0.5 * (1 - xi[1]), 0.5 * (1 + xi[1])};
    const double dsx[2] = {-0.5, 0.5};
    for (int b = 0; b < 2; ++b)
      for (int a = 0; a < 2; ++a) {
        const int k = a + 2 * b;
        N[k] = sx[a] * sy[b];
        dN[k][0] = dsx[a] * sy[b];
        dN[k][1] = sx[a] * dsx[b];
      }
  }
  void pressureBasis(const double[2], double Np[]) const override { Np[0] = 1.0; }
  const std::vector<ReferencePoint> &assemblyRule() const override { return gauss2_; }
  const std::vector<ReferencePoint> &errorRule() const override { return gauss3_; }

private:
  std::vector<ReferencePoint> gauss2_ = gaussRule(2);
  std::vector<ReferencePoint> gauss3_ = gaussRule(3);
};

} // namespace

std::unique_ptr<ElementType> createElementType(const std::string &name) {
  if (name == "q1p0") return std::make_unique<Q1P0>();
  return nullptr;
}

} // namespace lamina

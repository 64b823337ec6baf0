#include <cmath>

#include "lamina/rheology.hpp"

namespace lamina {
namespace rheology {

void isotropicViscous(double eta, Matrix3 C) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) C[i][j] = 0.0;
  C[0][0] = 2.0 * eta;
  C[1][1] = 2.0 * eta;
  C[2][2] = eta;  // s12 = eta * (2 D12)
}

bool isPositiveFinite(double value) { return std::isfinite(value) && value > 0.0; }

} // namespace rheology
} // namespace lamina

#include <gtest/gtest.h>

#include <cmath>

#include "lamina/rheology.hpp"
#include "lamina/summary.hpp"

using namespace lamina;

TEST(Json, RendersNestedObjectsListsAndNonFiniteAsNull) {
  JsonObject inner, outer;
  inner.set("u_L2", 0.5);
  outer.set("scene", "mms");
  outer.set("ranks", 2L);
  outer.set("its", std::vector<long>{3, 4});
  outer.set("bad", std::nan(""));
  outer.set("diagnostics", inner);
  outer.set("ranks", 3L);  // replaces, keeps order
  const std::string s = outer.render();
  EXPECT_NE(s.find("\"scene\": \"mms\""), std::string::npos);
  EXPECT_NE(s.find("\"ranks\": 3"), std::string::npos);
  EXPECT_EQ(s.find("\"ranks\": 2"), std::string::npos);
  EXPECT_NE(s.find("\"its\": [3, 4]"), std::string::npos);
  EXPECT_NE(s.find("\"bad\": null"), std::string::npos);
  EXPECT_NE(s.find("\"u_L2\": 0.5"), std::string::npos);
  EXPECT_LT(s.find("scene"), s.find("ranks"));
}

TEST(Rheology, IsotropicViscousMatrix) {
  double C[3][3];
  rheology::isotropicViscous(3.0, C);
  // s = C (D11, D22, 2 D12): s11 = 2 eta D11, s12 = eta * 2 D12.
  EXPECT_DOUBLE_EQ(C[0][0], 6.0);
  EXPECT_DOUBLE_EQ(C[1][1], 6.0);
  EXPECT_DOUBLE_EQ(C[2][2], 3.0);
  EXPECT_DOUBLE_EQ(C[0][1], 0.0);
  EXPECT_FALSE(rheology::isPositiveFinite(-1.0));
  EXPECT_FALSE(rheology::isPositiveFinite(std::nan("")));
  EXPECT_TRUE(rheology::isPositiveFinite(1e-30));
}

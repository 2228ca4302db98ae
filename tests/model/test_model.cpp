// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include "ehs/model/normal_form.hpp"
#include "ehs/model/plant_params.hpp"

using namespace ehs::model;

// The derived coefficients of (6) for Table I.
TEST(Model, DerivedCoefficientsMatchTableI) {
  const Coefficients c = derive_coefficients(PlantParams{});
  EXPECT_DOUBLE_EQ(c.a1, 500.0);
  EXPECT_DOUBLE_EQ(c.a2, 100.0);
  EXPECT_NEAR(c.a3, 4.812e-5, 1e-18);
  EXPECT_NEAR(c.h2 / 5.588e10, 1.0, 1e-3);
  EXPECT_NEAR(c.h3 / 3.857, 1.0, 1e-3);
  EXPECT_NEAR(c.bu / 1.6627e5, 1.0, 1e-4);
  EXPECT_NEAR(hydraulic_natural_frequency_rad_s(c), 1640.0, 1.0);
}

TEST(Model, ValidateNamesFieldAndRule) {
  PlantParams p;
  EXPECT_EQ(p.validate(), "");
  p.Vt_m3 = -1.0;
  EXPECT_NE(p.validate("plant.").find("plant.Vt: must be finite and > 0"), std::string::npos);
  p = PlantParams{};
  p.k_N_per_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(p.validate("plant.").find("plant.k"), std::string::npos);
}

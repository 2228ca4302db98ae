// SPDX-License-Identifier: BSD-3-Clause
// controller.dhat_max_m_s3 (BacksteppingGains): the law (55) uses the disturbance
// estimate clipped to +-bound, and with the default (inf) it is the unbounded law.
#include <gtest/gtest.h>

#include <limits>

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/backstepping.hpp"

namespace {

using ehs::rt::BacksteppingGains;
using ehs::rt::backstepping_law;

TEST(BacksteppingDhatBound, ClipsTheEstimateTheLawUses) {
  const auto c = ehs::model::derive_coefficients(ehs::model::PlantParams{});
  const ehs::rt::ReferenceSample ref{0.01, 0.02, -0.1, 0.3};
  const std::array<double, 4> z{0.008, 0.015, -0.2, 250.0};
  BacksteppingGains g;
  EXPECT_EQ(g.dhat_max_m_s3, std::numeric_limits<double>::infinity());
  const double unbounded = backstepping_law(c, g, z, ref).u_mA;
  g.dhat_max_m_s3 = 100.0;
  const double bounded = backstepping_law(c, g, z, ref).u_mA;
  EXPECT_NE(bounded, unbounded);
  BacksteppingGains plain;
  EXPECT_EQ(bounded, backstepping_law(c, plain, {z[0], z[1], z[2], 100.0}, ref).u_mA);
  EXPECT_EQ(backstepping_law(c, g, {z[0], z[1], z[2], -250.0}, ref).u_mA,
            backstepping_law(c, plain, {z[0], z[1], z[2], -100.0}, ref).u_mA);
  g.dhat_max_m_s3 = 0.0;  // no compensation
  EXPECT_EQ(backstepping_law(c, g, z, ref).u_mA, backstepping_law(c, plain, {z[0], z[1], z[2], 0.0}, ref).u_mA);
  EXPECT_NE(ehs::rt::BacksteppingGains{.dhat_max_m_s3 = -1.0}.validate().find("dhat_max_m_s3"), std::string::npos);
}

}  // namespace

// SPDX-License-Identifier: BSD-3-Clause
// ehs tune's math (ehs/analysis/tune.hpp): Section III (28)-(29) and Theorem 2's (51).
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "ehs/analysis/tune.hpp"

namespace {

TEST(Tune, SensitivityGainsSolve28) {
  for (const auto& [wn, zeta] : {std::pair{387.298, 1.0328}, {100.0, 1.0}, {62.8, 1.5}, {1000.0, 3.0}}) {
    const auto g = ehs::analysis::sensitivity_gains(wn, zeta);
    for (const auto& [k1, k2] : {std::pair{g.k1_slow, g.k2_fast}, {g.k1_alt, g.k2_alt}}) {
      EXPECT_NEAR(k1 * k2, wn * wn, 1e-12 * wn * wn) << wn << " " << zeta;
      EXPECT_NEAR(k1 + k2, 2.0 * zeta * wn, 1e-12 * wn) << wn << " " << zeta;
      EXPECT_GT(k1, 0.0);
      EXPECT_GT(k2, 0.0);
    }
    EXPECT_LE(g.k1_slow, g.k2_fast);
    // (27) at w_n: |E1/E3| = 1 / (2 zeta w_n^2).
    EXPECT_NEAR(std::abs(ehs::analysis::sensitivity(g.k1_slow, g.k2_fast, wn)), 1.0 / (2.0 * zeta * wn * wn),
                1e-12 / (wn * wn));
  }
  // Table I's k1 = 300, k2 = 500 back from their w_n and zeta.
  const double wn = std::sqrt(300.0 * 500.0), zeta = 800.0 / (2.0 * wn);
  const auto g = ehs::analysis::sensitivity_gains(wn, zeta);
  EXPECT_NEAR(g.k1_slow, 300.0, 1e-9);
  EXPECT_NEAR(g.k2_fast, 500.0, 1e-9);
  EXPECT_THROW((void)ehs::analysis::sensitivity_gains(100.0, 0.7), std::invalid_argument);
  EXPECT_THROW((void)ehs::analysis::sensitivity_gains(-1.0, 1.2), std::invalid_argument);
}

TEST(Tune, PetaSolvesTheLyapunovEquation51) {
  ehs::model::PlantParams plant;
  ehs::analysis::OperatingRange range;
  for (const auto& g : {ehs::rt::HgesoGains::from_bandwidth(5000.0, 0.1), ehs::rt::HgesoGains::from_bandwidth(2000.0, 0.01),
                        ehs::rt::HgesoGains{{4.0, 6.0, 4.0, 1.0}, 0.001}, ehs::rt::HgesoGains{{10.0, 35.0, 50.0, 24.0}, 0.002}}) {
    const auto o = ehs::analysis::observer_conditions(plant, g, range);
    EXPECT_LE(ehs::analysis::lyapunov_residual(g, o.P_eta), 1e-9);
    // P symmetric positive definite, lambda_max its largest eigenvalue (>= every diagonal entry).
    for (int i = 0; i < 4; ++i) {
      EXPECT_GT(o.P_eta[static_cast<std::size_t>(5 * i)], 0.0);
      EXPECT_LE(o.P_eta[static_cast<std::size_t>(5 * i)], o.lambda_max_P * (1 + 1e-12));
      for (int j = 0; j < 4; ++j) EXPECT_DOUBLE_EQ(o.P_eta[static_cast<std::size_t>(4 * i + j)], o.P_eta[static_cast<std::size_t>(4 * j + i)]);
    }
    for (const auto& e : o.eig_A_eta) EXPECT_LT(e.real(), 0.0);
    // (49): the largest epsilon satisfies epsilon = bound(epsilon) (within the bisection).
    EXPECT_GT(o.epsilon_max, 0.0);
    EXPECT_EQ(o.satisfied, g.epsilon < o.epsilon_bound);
  }
  // Distinct poles -1..-4 (l = 10, 35, 50, 24): eigenvalues exactly those.
  const auto o = ehs::analysis::observer_conditions(plant, ehs::rt::HgesoGains{{10.0, 35.0, 50.0, 24.0}, 0.002}, range);
  double sum = 0.0;
  for (const auto& e : o.eig_A_eta) sum += e.real();
  EXPECT_NEAR(sum, -10.0, 1e-9);
  EXPECT_THROW((void)ehs::analysis::observer_conditions(plant, ehs::rt::HgesoGains{{-1.0, 6.0, 4.0, 1.0}, 0.1}, range),
               std::invalid_argument);
}

}  // namespace

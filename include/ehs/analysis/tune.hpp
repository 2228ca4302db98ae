// SPDX-License-Identifier: BSD-3-Clause
// The gain-tuning procedure of Section III (steps 1-6, (26)-(29)) and the observer conditions of
// Theorem 2 ((45)-(51)), plus the sampled design's discrete observer gains and k_d bound
// (docs/design-tools.md).
#pragma once

#include <array>
#include <complex>
#include <string>

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/backstepping.hpp"
#include "ehs/rt/hgeso.hpp"

namespace ehs::analysis {

/// Steps 1-5: the sensitivity function (27) E1/E3 = 1 / (s^2 + (k1 + k2) s + k1 k2) with
/// k1 k2 = w_n^2 and k1 + k2 = 2 zeta w_n (28)-(29): k1, k2 are the two roots of
/// s^2 - 2 zeta w_n s + w_n^2 (real for zeta >= 1).
struct SensitivityGains {
  double k1_slow = 0, k2_fast = 0;  ///< the choice made (k1 <= k2: the inner e2 loop faster, as Table I's 300 / 500)
  double k1_alt = 0, k2_alt = 0;    ///< the other solution (k1 and k2 swapped)
};
/// Throws std::invalid_argument (naming the setting) unless w_n > 0 and zeta >= 1.
[[nodiscard]] SensitivityGains sensitivity_gains(double wn_rad_s, double zeta);

/// |E1/E3|(j w) of (27), and its phase [rad].
[[nodiscard]] std::complex<double> sensitivity(double k1, double k2, double w_rad_s) noexcept;

/// The operating range over which gamma_phi (47)-(48) is bounded.
struct OperatingRange {
  double max_current_mA = 50.0;         ///< |u| <= this
  double max_load_pressure_fraction = 0.8;  ///< |P_L| (true and estimated) <= this * P_s
};

struct ObserverConditions {
  rt::HgesoGains gains;                  ///< l1..l4, epsilon
  std::array<std::complex<double>, 4> eig_A_eta{};
  std::array<double, 16> P_eta{};        ///< row-major solution of (51)
  double lambda_max_P = 0;
  double gamma_A1 = 0;                   ///< (45) at this epsilon
  double gamma_phi = 0;                  ///< (47)-(48) over the operating range
  double epsilon_bound = 0;              ///< (49) with theta = 1/2 (its best choice): 1 / (4 lambda_max (gamma_A1 + gamma_phi))
  bool satisfied = false;                ///< epsilon < epsilon_bound
  double epsilon_max = 0;                ///< the largest epsilon (same l_i) that satisfies (49)
};
/// Theorem 2 for the given gains on the nominal plant. Throws std::invalid_argument if A_eta is
/// not Hurwitz.
[[nodiscard]] ObserverConditions observer_conditions(const model::PlantParams& plant, const rt::HgesoGains& g,
                                                     const OperatingRange& range);

/// Residual of (51): ||A^T P + P A + I||_max / ||P||_max (for tests).
[[nodiscard]] double lyapunov_residual(const rt::HgesoGains& g, const std::array<double, 16>& P);

}  // namespace ehs::analysis

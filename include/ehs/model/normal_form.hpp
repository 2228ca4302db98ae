// SPDX-License-Identifier: BSD-3-Clause
// The normal form (7)-(9) of the EHS model (6), computed with *nominal* coefficients.
//
//   z1 = x1, z2 = x2, z3 = -a1 x1 - a2 x2 + a3 x3 + d2                              (7)
//   dz3/dt = alpha(z) + beta(z, u) u + d                                             (8)
//   alpha(z) = -a1 h3 z1 - (a1 + a2 h3 + a3 h2) z2 - (a2 + h3) z3                    (9)
//   beta(z, u) = a3 b_u sqrt(P_s - sgn(u) (a1 z1 + a2 z2 + z3) / a3)                 (9)
//   (a single rod's drop: model::valve_drop_Pa, docs/fidelity.md)
//
// The square root needs P_s - sgn(u) P_L > 0 (Remark 1). For *estimated* states this can fail;
// beta() then evaluates the root at a floor of kMinValveDrop * P_s, so that it is always
// positive and finite (documented in docs/paper-deviations.md).
#pragma once

#include <array>
#include <cmath>

#include "ehs/model/plant_params.hpp"

namespace ehs::model {

/// Smallest valve pressure drop, as a fraction of P_s, used inside beta() (see header comment).
inline constexpr double kMinValveDrop = 0.01;

/// sgn with sgn(0) = 0, as in (2).
[[nodiscard]] constexpr double sgn(double v) noexcept { return (v > 0.0) - (v < 0.0); }

/// The load pressure implied by z under the nominal model with d2 = 0: (a1 z1 + a2 z2 + z3)/a3.
[[nodiscard]] inline double load_pressure_from_z(const Coefficients& c, double z1, double z2,
                                                 double z3) noexcept {
  return (c.a1 * z1 + c.a2 * z2 + z3) / c.a3;
}

/// alpha(z), eq. (9).
[[nodiscard]] inline double alpha(const Coefficients& c, double z1, double z2, double z3) noexcept {
  return -c.a1 * c.h3 * z1 - (c.a1 + c.a2 * c.h3 + c.a3 * c.h2) * z2 - (c.a2 + c.h3) * z3;
}

/// beta(z, u), eq. (9), given sgn(u) (the sign resolution of (14)-(15) is the caller's).
[[nodiscard]] inline double beta(const Coefficients& c, double z1, double z2, double z3,
                                 double sign_u) noexcept {
  const double drop = valve_drop_Pa(c, sign_u, load_pressure_from_z(c, z1, z2, z3));
  const double floor = kMinValveDrop * c.Ps;
  return c.a3 * c.bu * std::sqrt(drop > floor ? drop : floor);
}

}  // namespace ehs::model

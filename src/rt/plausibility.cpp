// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/plausibility.hpp"

#include <cmath>
#include <cstdio>

#include "ehs/model/normal_form.hpp"

namespace ehs::rt {

std::string check_model_coefficients(const model::PlantParams& plant) {
  // The coefficients themselves (finite, signs) are PlantParams::validate()'s rules; this adds the
  // plausibility of what they make together.
  const model::Coefficients c = model::derive_coefficients(plant);
  const double wh = std::sqrt(c.a1 + c.a3 * c.h2);
  if (!(wh <= kMaxHydraulicFrequency_rad_s)) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "plant: the hydraulic natural frequency sqrt(a1 + a3 h2) must be <= %g rad/s to be physically "
                  "plausible (got %g rad/s); check plant.m_kg, plant.Ap_m2, plant.beta_e_Pa, plant.Vt_m3, "
                  "plant.k_N_per_m",
                  kMaxHydraulicFrequency_rad_s, wh);
    return buf;
  }
  return {};
}

}  // namespace ehs::rt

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
                  "plausible (got %g rad/s); check plant.m, plant.Ap, plant.beta_e, plant.Vt, "
                  "plant.k",
                  kMaxHydraulicFrequency_rad_s, wh);
    return buf;
  }
  return {};
}

std::string check_joint_rules(const model::PlantParams& plant, double rated_current_mA) {
  if (std::string e = check_model_coefficients(plant); !e.empty()) return e;
  // The current limit against the valve: x_v = kv i at the rated current, the spool's largest
  // opening in (1). A current written in A or uA (or kv in the wrong unit) is off by 1e3..1e6.
  const double opening_m = plant.kv_m_per_mA * rated_current_mA;
  if (!(opening_m >= kMinValveOpening_m && opening_m <= kMaxValveOpening_m)) {
    char buf[420];
    std::snprintf(buf, sizeof buf,
                  "axis.rated_current_mA: must give a valve opening plant.kv * axis.rated_current_mA in [%g, %g] m "
                  "(1 um to 10 mm: a current written in A or uA, or plant.kv in mm/mA or um/mA, is a unit slip) "
                  "(got %g mA x %g m/mA = %g m)",
                  kMinValveOpening_m, kMaxValveOpening_m, rated_current_mA, plant.kv_m_per_mA, opening_m);
    return buf;
  }
  return {};
}

std::string check_compensated_load(const model::PlantParams& plant, double load_force_N) {
  const double piston_force_N = plant.Ps_Pa * plant.Ap_m2;
  if (!(std::fabs(load_force_N) < piston_force_N)) {
    char buf[420];
    std::snprintf(buf, sizeof buf,
                  "backstepping.load_force_N: must be below the piston's largest force plant.Ps * plant.Ap in "
                  "magnitude (else the load pressure |F_L| / A_p that (72) compensates reaches the supply pressure) "
                  "(got |%g| N >= %g Pa x %g m^2 = %g N)",
                  load_force_N, plant.Ps_Pa, plant.Ap_m2, piston_force_N);
    return buf;
  }
  return {};
}

}  // namespace ehs::rt

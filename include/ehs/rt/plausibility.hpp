// SPDX-License-Identifier: BSD-3-Clause
// Setup-time checks that the settings of a controller give finite, physically meaningful derived
// quantities (the individual fields may each be valid and still give an infinite coefficient,
// e.g. m_kg = 1e-300 or beta_e_Pa = 1e308). Used by every controller's validate(); not on the
// stepping path.
#pragma once

#include <string>

#include "ehs/model/plant_params.hpp"

namespace ehs::rt {

/// The highest hydraulic natural frequency sqrt(a1 + a3 h2) accepted (16 kHz; real servo axes:
/// 10 Hz .. 1 kHz).
inline constexpr double kMaxHydraulicFrequency_rad_s = 1e5;

/// The valve opening at the rated current, plant.kv * axis.rated_current_mA, must lie in
/// [kMinValveOpening_m, kMaxValveOpening_m]: servo valves open 0.1 .. 2 mm at their rated current.
inline constexpr double kMinValveOpening_m = 1e-6;
inline constexpr double kMaxValveOpening_m = 1e-2;

/// The joint rules of a controller's settings (rules between keys that each passed their own):
/// every controller's validate() calls this with its nominal plant and its axis's current limit,
/// so the scenario loader (ehs run, --set, Python), the C ABI and the configuration library refuse
/// the same settings with the same message ("KEY: must ... (got ...)", scenario keys). Empty if
/// they pass. Assumes plant.validate() and the axis settings' field rules passed.
[[nodiscard]] std::string check_joint_rules(const model::PlantParams& plant, double rated_current_mA);

/// The load F_L that the conventional backstepping (72) compensates (backstepping.load_force_N):
/// |F_L| below the piston's largest force plant.Ps * plant.Ap (else the load pressure it assumes,
/// |F_L| / A_p, would reach the supply pressure). Empty if it passes.
[[nodiscard]] std::string check_compensated_load(const model::PlantParams& plant, double load_force_N);

/// Empty if the hydraulic natural frequency derived from `plant` is at most
/// kMaxHydraulicFrequency_rad_s (and finite); else a message naming it, the plant fields to check
/// and the value. Assumes plant.validate() is empty: that checks each coefficient of (6) (finite,
/// with the sign physics requires) by the keys it is made of.
[[nodiscard]] std::string check_model_coefficients(const model::PlantParams& plant);

}  // namespace ehs::rt

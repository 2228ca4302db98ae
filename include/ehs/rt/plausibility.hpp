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

/// Empty if the hydraulic natural frequency derived from `plant` is at most
/// kMaxHydraulicFrequency_rad_s (and finite); else a message naming it, the plant fields to check
/// and the value. Assumes plant.validate() is empty: that checks each coefficient of (6) (finite,
/// with the sign physics requires) by the keys it is made of.
[[nodiscard]] std::string check_model_coefficients(const model::PlantParams& plant);

}  // namespace ehs::rt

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

/// Empty if every coefficient of the normal form (6) derived from `plant` is finite and has the
/// sign physics requires (a3, h2, b_u, 1/m, P_s > 0; a1, a2, h3 >= 0) and the hydraulic natural
/// frequency is at most kMaxHydraulicFrequency_rad_s; else a message naming the coefficient, its formula and the plant fields
/// to check, with the offending value.
[[nodiscard]] std::string check_model_coefficients(const model::PlantParams& plant);

}  // namespace ehs::rt

// SPDX-License-Identifier: BSD-3-Clause
// Rules on a scenario as a whole: settings that are each valid but together impossible or
// implausible, and quantities derived from several settings (sample counts, coefficients of
// (6)) that must stay finite and bounded. Scenario::validate() applies them last, after every
// setting passed its own rule, so each rule may assume finite, individually valid values.
// The joint rules of what a controller is created from (plant, current limit, the load (72)
// compensates) are the real-time core's (ehs/rt/plausibility.hpp), which every controller's
// validate() calls: the C ABI and the configuration library refuse the same settings with the same
// message; joint_rules() calls them too (first), then adds the simulation's own: the simulated
// plant (uncertainty), friction and load against the piston, the run's reference against the
// stroke and the current, sample counts.
#pragma once

#include <string>

#include "ehs/scenario/scenario.hpp"

namespace ehs::scenario {

/// Largest factor between the simulated (true) and the nominal value of a plant parameter that
/// uncertainty.* may give: 1 + uncertainty.X must be in [1 / kMaxUncertaintyFactor, kMaxUncertaintyFactor].
inline constexpr double kMaxUncertaintyFactor = 1.0e3;
/// friction.fc, friction.fs and friction.fv * (1 m/s) must stay below this many times the
/// piston's largest force plant.Ps * plant.Ap.
inline constexpr double kMaxFrictionPerPistonForce = 1.0e3;
/// Largest friction.tanh_slope [s/m]: tanh(s v) switching within 1 um/s.
inline constexpr double kMaxTanhSlope_s_per_m = 1.0e6;

/// Empty if the scenario passes every joint rule; else the first problem, naming the keys, the
/// rule and the values.
[[nodiscard]] std::string joint_rules(const Scenario& s);

/// The largest |x1d| and |dx1d/dt| of the scenario's reference over [0, sim.duration_s].
struct ReferenceBounds {
  double max_abs_position_m = 0.0;
  double max_abs_velocity_m_per_s = 0.0;
};
[[nodiscard]] ReferenceBounds reference_bounds(const rt::ReferenceParams& r, double duration_s);

}  // namespace ehs::scenario

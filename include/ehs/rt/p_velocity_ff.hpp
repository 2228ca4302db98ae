// SPDX-License-Identifier: BSD-3-Clause
// P + velocity (and acceleration) feedforward: the position loop of most industrial servo-hydraulic axes, as a
// baseline. The loop commands a piston velocity, and the valve current that gives it comes from
// the nominal flow gain of the valve and cylinder (no integrator, no observer):
//   v_cmd = kp (r - y) + kff r' + kaff r''                        [m/s], kp the loop gain [1/s]
//   u     = v_cmd / K_v,  K_v = b_u sqrt(P_s) / h2 = C_d w k_v sqrt(P_s / rho) / A_p   [m/s per mA]
// (the no-load flow gain of (1)-(2) over the piston area, from the coefficients of (6)); with the
// load pressure measured (AxisInput::load_pressure_Pa finite) and flow_gain_at_load, the flow gain
// at the load, b_u sqrt(P_s - sgn(v_cmd) P_L) / h2, as in (6). u is clipped to +-rated current.
// The classic tuning rule: kp below the hydraulic damping times the natural frequency,
// kp <~ 2 zeta_h w_h; kff = 1 follows the reference velocity; kaff [s] (default 0) leads the command
// by the reference acceleration, about 2 zeta_h / w_h for the lag of the hydraulic resonance.
// Real-time core: standard library only, no allocation, no exceptions while stepping.
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"
#include "ehs/model/plant_params.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/rt/sampled_controller.hpp"

namespace ehs::rt {

struct PVelocityFfParams {
  double kp_1_s = 100.0;               ///< position loop gain [1/s] (Table I plant, 1 kHz: unstable above ~270)
  double velocity_feedforward = 1.0;   ///< kff on dx1d/dt [-]; 1 = the reference velocity
  double acceleration_feedforward_s = 0.0;  ///< kaff on d2x1d/dt2 [s]; 0 = none
  bool flow_gain_at_load = false;      ///< use the measured load pressure in the flow gain

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.kp_1_s, {"kp_1_s", "1/s", "position loop gain: commanded velocity per position error"}, positive());
    v.number(self.velocity_feedforward, {"velocity_feedforward", "-", "feedforward of the reference velocity dx1d/dt (1 = all)"},
             closed(0.0, 2.0));
    v.number(self.acceleration_feedforward_s,
             {"acceleration_feedforward_s", "s",
              "feedforward of the reference acceleration d2x1d/dt2 into the commanded velocity (0 = none; about "
              "2 zeta_h / w_h offsets the lag of the hydraulic resonance)"},
             closed(0.0, 1.0));
    v.flag(self.flow_gain_at_load, {"flow_gain_at_load", "-",
                               "compensate the flow gain for the measured load pressure (sensors.pressure; without a "
                               "finite sample: the no-load gain)"});
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

struct PVelocityFfControllerParams {
  AxisSettings axis{};
  model::PlantParams plant{};  ///< nominal plant: the flow gain
  PVelocityFfParams law{};
  ReferenceParams reference{};
  /// Empty if valid; else the first problem, naming the key (law_prefix for `law`).
  [[nodiscard]] std::string validate(std::string_view law_prefix = "p_vff.") const;
};

/// Diagnostics: v_cmd (the commanded velocity), K_v (the flow gain used).
class PVelocityFfController final : public SampledController<PVelocityFfController>,
                                    public TunableController<PVelocityFfControllerParams> {
 public:
  /// Throws std::invalid_argument with params.validate() if it is not empty.
  explicit PVelocityFfController(const PVelocityFfControllerParams& params);
  [[nodiscard]] std::span<const DiagnosticInfo> diagnostics() const noexcept override;

 private:
  EHS_RT_SAMPLED_LAW_HOOKS(PVelocityFfController);
  EHS_RT_RUNTIME_PARAMS_HOOKS(PVelocityFfControllerParams);

  PVelocityFfControllerParams p_;
  model::Coefficients c_;
  PVelocityFfControllerParams prepared_{};  ///< the pending slot of a run-time change
  model::Coefficients prepared_c_{};
  double v_cmd_ = 0.0, gain_ = 0.0;
};

}  // namespace ehs::rt

// SPDX-License-Identifier: BSD-3-Clause
// PID position controller: what many hydraulic axes run today, as a baseline.
//
// Continuous law (ISA form, derivative on the measurement, first-order derivative filter):
//   v = kp (r - y) + I + D + kff dr/dt,   dI/dt = ki (r - y) [+ (u - v)/Tt],
//   Tf dD/dt + D = -kd dy/dt,             u = clamp(v, -u_max, u_max)
// Discretisation at Ts (Astrom & Wittenmark, Computer-Controlled Systems, ch. 8):
//   D_k     = Tf/(Tf + Ts) D_{k-1} - kd/(Tf + Ts) (y_k - y_{k-1})      backward Euler (stable for
//                                                                       any Tf >= 0; Tf = 0 is the
//                                                                       plain backward difference)
//   v_k     = kp e_k + I_k + D_k + kff r'_k,   e_k = r_k - y_k
//   u_k     = clamp(v_k, -u_max, u_max),  u_max = the axis's rated current
//   I_{k+1} = I_k + ki Ts e_k + (Ts/Tt)(u_k - v_k)                      forward Euler, back-calculation
//   or, with conditional integration, I_{k+1} = I_k + ki Ts e_k unless u_k is clipped and e_k
//   drives further into the limit (then I_{k+1} = I_k).
// At the first sample (and after reset) y_{k-1} = y_k, D = 0 and I = 0: no derivative kick.
// The derivative acts on y only, so a reference step gives no derivative kick either.
// Real-time core: standard library only, no allocation, no exceptions while stepping.
#pragma once

#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

#include "ehs/rt/axis_controller.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/rt/sampled_controller.hpp"

namespace ehs::rt {

enum class AntiWindup { None, BackCalculation, ConditionalIntegration };

/// Discrete PID settings. Units for a position axis: e in m, u in mA. The sample time and the
/// output limit are the axis's (AxisSettings::sample_time_s, +-rated_current_mA).
struct PidParams {
  double kp = 10000.0;               ///< proportional gain [mA/m] (EHS: crossover ~ kp K_q = 100 rad/s)
  double ki = 60000.0;               ///< integral gain [mA/(m s)]
  double kd = 0.0;                   ///< derivative gain [mA s/m]
  double derivative_filter_s = 2e-3; ///< Tf of the derivative filter [s], >= 0
  double velocity_feedforward = 0.0; ///< kff [mA/(m/s)] on dr/dt; 0 = plain PID (EHS: 1/K_q ~ 97)
  AntiWindup anti_windup = AntiWindup::BackCalculation;
  double tracking_time_s = 0.05;     ///< Tt of back-calculation [s] (Astrom: sqrt(Ti Td) or ~Ti)

  /// The gains and filter (the sample time and output limits come from the axis settings).
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.kp, {"kp", "mA/m", "PID proportional gain"}, non_negative());
    v.number(self.ki, {"ki", "mA/(m s)", "PID integral gain"}, non_negative());
    v.number(self.kd, {"kd", "mA s/m", "PID derivative gain (on the measurement)"}, non_negative());
    v.number(self.derivative_filter_s, {"derivative_filter_s", "s", "time constant Tf of the derivative filter"},
             non_negative());
    v.number(self.velocity_feedforward, {"velocity_feedforward", "mA/(m/s)", "feedforward gain on dx1d/dt (0 = plain PID)"},
             finite());
    v.choice(self.anti_windup, {"anti_windup", "-", "anti-windup at the output limits +-axis.rated_current_mA"},
             Choices<AntiWindup>{{{"back_calculation", AntiWindup::BackCalculation},
                                  {"conditional", AntiWindup::ConditionalIntegration},
                                  {"none", AntiWindup::None}}});
    v.number(self.tracking_time_s, {"tracking_time_s", "s", "tracking time constant Tt of back-calculation"}, positive());
  }
  /// Empty if valid; else the first problem naming prefix + the field, the rule and the value.
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
};

/// Everything one update computed (for tests and logging).
struct PidTerms {
  double p = 0, i = 0, d = 0, ff = 0;  ///< the terms of v_k (i is I_k, before the update)
  double v = 0;                        ///< unclipped output
  double u = 0;                        ///< clipped output
  bool clipped = false;
};

/// The discrete PID above. Pure math: no fault handling (see PidController).
class DiscretePid {
 public:
  DiscretePid() = default;
  /// Throws std::invalid_argument with p.validate() if it is not empty, or if Ts or the output
  /// limit is not finite and > 0. The output is clipped to +-output_limit_mA.
  DiscretePid(const PidParams& p, double sample_time_s, double output_limit_mA);

  /// One sample: reference r, its derivative rd (used by the feedforward only), measurement y.
  PidTerms update(double r, double rd, double y) noexcept;
  void reset() noexcept;
  /// New gains and output limit, keeping the state (I, D, y_{k-1}): a run-time change. Assumes
  /// p.validate() is empty and the limit is finite and > 0.
  void set_params(const PidParams& p, double output_limit_mA) noexcept {
    p_ = p;
    limit_mA_ = output_limit_mA;
  }
  [[nodiscard]] double integral() const noexcept { return I_; }
  [[nodiscard]] const PidParams& params() const noexcept { return p_; }

 private:
  PidParams p_{};
  double Ts_ = 1e-3, limit_mA_ = 50.0;
  double I_ = 0.0, D_ = 0.0, y_prev_ = 0.0;
  bool started_ = false;
};

/// The PID as a sampled position controller (AxisController) with the shared fault policy.
struct PidControllerParams {
  AxisSettings axis{};         ///< Ts, stroke, rated current (= the PID's output limit), faults
  PidParams pid{};
  ReferenceParams reference{};
  [[nodiscard]] std::string validate() const;
};

class PidController final : public SampledController<PidController>,
                            public TunableController<PidControllerParams> {
 public:
  /// Throws std::invalid_argument with params.validate() if it is not empty.
  explicit PidController(const PidControllerParams& params);
  /// A rejected sample leaves the PID state untouched and applies the guard's safe current.
  /// Diagnostics: y (the measurement used; 0 on a rejected sample); k_d = 0.
  [[nodiscard]] std::span<const DiagnosticInfo> diagnostics() const noexcept override;
  [[nodiscard]] const DiscretePid& pid() const noexcept { return pid_; }

 private:
  EHS_RT_SAMPLED_LAW_HOOKS(PidController);
  EHS_RT_RUNTIME_PARAMS_HOOKS(PidControllerParams);

  PidControllerParams p_;
  PidControllerParams prepared_{};  ///< the pending slot of a run-time change
  DiscretePid pid_;
  double y_ = 0.0;
};

}  // namespace ehs::rt

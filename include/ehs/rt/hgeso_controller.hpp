// SPDX-License-Identifier: BSD-3-Clause
// The proposed method as a sampled controller: discrete HGESO (discrete_hgeso.hpp) +
// the output-feedback nonlinear-gain backstepping law (55) (backstepping.hpp), at Ts.
//
// Per sample k (time stamp t_k, measurement y_k):
//   1. SampleGuard::check: a rejected sample gives the held/decaying current of the fault
//      policy (axis_controller.hpp), and the observer only predicts.
//   2. Observer: predict with the current applied over the last period, correct with y_k
//      (first good sample, or after a long fault: initialise at (y_k, 0, 0, 0)).
//   3. Law (55) on the corrected estimate predicted law_lead_samples periods ahead with the
//      previous current held (0.5 by default: the command is held over [t_k, t_k+1), so its
//      mean instant is t_k + Ts/2), reference at the same instant, nonlinear gain (13) bounded by
//        k_d <= kd_max = max(0, kappa / Ts - k3),  i.e. (k3 + k_d) Ts <= kappa
//      (and by gains.kd_max_rad_s if that is smaller). Why: the e3 loop of (55) is first order,
//      de3/dt = -(k3 + k_d) e3 + ..., closed through a ZOH and an estimate that is one period
//      old at the next update; its discrete pole ~ 1 - (k3 + k_d) Ts is stable only below 2 and
//      well damped only well below 1 (docs/realtime-core.md).
//   4. Saturation at +-rated_current_mA; the applied (saturated) current is what the observer's
//      next prediction uses.
// Status: the precedence of axis_controller.hpp (SampledController, sampled_controller.hpp).
// Real-time core: step() never throws, never allocates, never outputs NaN.
#pragma once

#include <array>
#include <limits>
#include <optional>
#include <string>

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/rt/backstepping.hpp"
#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/rt/sampled_controller.hpp"

namespace ehs::rt {

/// The sample-rate settings of the proposed controller, described once (controller.kappa and
/// controller.law_lead_samples, the C ABI's fields, HgesoControllerParams::validate()). D is
/// double or const double.
template <class V, class D>
void describe_sampled_law(V& v, D& kappa, D& law_lead_samples) {
  v.number(kappa, {"kappa", "-", "sampled controller: bound (k3 + k_d) Ts <= kappa on (13); inf = the paper's unbounded (13)"},
           param::Range{0.0, 1.0, false, true, true, ""});
  v.number(law_lead_samples,
           {"law_lead_samples", "-", "sampled controller: evaluate (55) on the estimate predicted this many periods ahead"},
           param::closed(0.0, 2.0));
}

/// controller.input_gain_factor, described once (the scenario key, the C ABI's field,
/// HgesoControllerParams::validate()): the controller's model of the valve gain is this x
/// plant.kv. D is double or const double.
template <class V, class D>
void describe_input_gain_factor(V& v, D& input_gain_factor) {
  v.number(input_gain_factor,
           {"input_gain_factor", "-",
            "sampled controller: its model's valve gain is this x plant.kv (the simulated plant keeps plant.kv); > 1 "
            "overestimates the input gain (docs/design-tools.md)"},
           param::closed(0.1, 10.0));
}

/// Everything the sampled HGESO controller needs. Plain aggregate with the paper's defaults.
struct HgesoControllerParams {
  AxisSettings axis{};               ///< Ts, stroke, rated current, fault policy
  model::PlantParams plant{};        ///< nominal plant (the controller's model)
  BacksteppingGains gains{};         ///< k1..k4, v of (55), (13)
  ReferenceParams reference{};       ///< x1d(t), evaluated at the sample time stamps
  /// observer.bandwidth_rad_s = omega_o (error eigenvalues at exp(-omega_o Ts)), or given Lc.
  DiscreteHgesoParams observer{};
  double kappa = 0.5;                ///< bound (k3 + k_d) Ts <= kappa on (13), in (0, 1]; inf = unbounded
  double law_lead_samples = 0.5;     ///< evaluate (55) on the estimate predicted this many periods
                                     ///< ahead (0.5: the mean delay of the zero-order hold), [0, 2]
  /// The controller's model of the valve gain is input_gain_factor x plant.kv (b_u of the observer
  /// and the law, beta of (9)), in [0.1, 10]; 1 = the nominal plant. docs/design-tools.md.
  double input_gain_factor = 1.0;

  /// Empty if valid; else the first problem naming the field and the rule.
  [[nodiscard]] std::string validate() const;
  /// The bound kd_max = max(0, kappa / Ts - k3), combined with gains.kd_max_rad_s.
  [[nodiscard]] double kd_bound_rad_s() const noexcept;
  /// The plant the controller models: plant with kv_m_per_mA x input_gain_factor.
  [[nodiscard]] model::PlantParams model_plant() const noexcept {
    model::PlantParams m = plant;
    m.kv_m_per_mA *= input_gain_factor;
    return m;
  }
};

class HgesoBacksteppingController final : public SampledController<HgesoBacksteppingController>,
                                          public TunableController<HgesoControllerParams> {
 public:
  /// Throws std::invalid_argument with params.validate() if it is not empty.
  explicit HgesoBacksteppingController(const HgesoControllerParams& params);

  /// z1_hat..z4_hat, k_d (k_d is 0 on a rejected sample).
  [[nodiscard]] std::span<const DiagnosticInfo> diagnostics() const noexcept override;
  [[nodiscard]] const HgesoControllerParams& params() const noexcept { return p_; }
  [[nodiscard]] const DiscreteHgeso& observer() const noexcept { return observer_; }
  [[nodiscard]] double kd_max_rad_s() const noexcept { return gains_.kd_max_rad_s; }

 private:
  EHS_RT_SAMPLED_LAW_HOOKS(HgesoBacksteppingController);
  EHS_RT_RUNTIME_PARAMS_HOOKS(HgesoControllerParams);

  /// The pending slot of a run-time change (sampled_controller.hpp): everything derived.
  struct Prepared {
    HgesoControllerParams p;
    model::Coefficients c;
    BacksteppingGains gains;                ///< with the sampled bound kd_bound_rad_s()
    std::optional<DiscreteHgeso> observer;  ///< discretised at Ts, gains designed or checked
  };
  Prepared prepared_;

  HgesoControllerParams p_;
  model::Coefficients c_;
  BacksteppingGains gains_;  ///< p_.gains with the sampled bound applied
  DiscreteHgeso observer_;
  double k_d_ = 0.0;         ///< the nonlinear gain of the last command (0 after a rejection)
};

}  // namespace ehs::rt

// SPDX-License-Identifier: BSD-3-Clause
// The conventional backstepping controller (72) of the paper's experiment, the baseline of
// Table II, as a sampled controller. Symbols follow (6) (docs/paper-deviations.md item 4: (72)'s h1, h2, h3 are
// h2, h3, b_u here; a4 = 1/m multiplies the load F_L; errors are desired minus actual and
// "e2 = x2d - dx2/dt", "e3 = x3d - dx3/dt" are misprints for x2 and x3):
//
//   e0 = int_0^t e1,   e1 = x1d - x1
//   x2d = k1b e1 + x1d' + k0b e0,                             e2 = x2d - x2
//   x3d = (k2b e2 + x2d' + a1 x1 + a2 x2 + a4 F_L + e1) / a3,   e3 = x3d - x3
//   u   = N / (b_u sqrt(P_s - sgn(N) x3)),  N = k3b e3 + x3d' + h2 x2 + h3 x3 + a3 e2       (72)
//
// (With these, e1' = -k1b e1 - k0b e0 + e2, e2' = -k2b e2 - e1 + a3 e3, e3' = -k3b e3 - a3 e2
// along the nominal model: the usual backstepping cancellation.)
// Derivatives of the virtual controls [B1]-[B2], analytic along the nominal model (6) with the
// model acceleration A = -a1 x1 - a2 x2 + a3 x3 - a4 F_L (friction unknown to the controller,
// F_L constant) and the reference derivatives:
//   e1' = x1d' - x2,   e1'' = x1d'' - A
//   x2d' = k1b e1' + x1d'' + k0b e1                                                       [B1]
//   x2d'' = k1b e1'' + x1d''' + k0b e1'
//   x3d' = (k2b (x2d' - A) + x2d'' + a1 x2 + a2 A + e1') / a3                              [B2]
// Neither needs u, so (72) is explicit. Unit-tested against finite differences along the model.
//
// Sampled form (the experiment, docs/paper-deviations.md item 4), at each good sample k with time step
// dt = t_k - t_{k-1} (the interval between good samples):
//   x1 = y_k;  x2 = (y_k - y_{k-1}) / dt  (first-order difference of the sampled position),
//     optionally low-pass filtered: x2f_k = x2f_{k-1} + (1 - exp(-w_f dt)) (x2_k - x2f_{k-1})
//     (velocity_filter_rad_s > 0; default 0 = off, as printed);  x2 = 0 at the first sample;
//   x3 = the measured load pressure (PressureSource::Sensor) or the HGESO estimate
//     x3_hat = (a1 z1 + a2 z2 + z3 + a4 F_L)/a3 of a DiscreteHgeso (PressureSource::Observer).
//     The observer's z3 is the true acceleration, which contains the load; (72) models the load
//     explicitly (a4 F_L in x3d), so the pressure consistent with it adds the known load back.
//     Without that term x3_hat is F_L/A_p = 2.1 MPa low and the loop fights a constant bias;
//   e0_k = e0_{k-1} + dt e1_k (rectangle rule with the current error; e0 = 0 at the first sample).
// The square root uses the floor kMinValveDrop * P_s of normal_form.hpp.
// Faults: the shared SampleGuard policy (axis_controller.hpp); with the sensor as pressure
// source a non-finite pressure is a fault (NonFinitePressure). A rejected sample updates nothing
// except that the observer (if any) predicts with the applied current.
// Real-time core: step() never throws, never allocates, never outputs NaN.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

#include "ehs/model/normal_form.hpp"
#include "ehs/model/plant_params.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/rt/sampled_controller.hpp"

namespace ehs::rt {

/// Gains of (72) as printed, and the load the paper's controller knows.
struct ConventionalBacksteppingGains {
  double k0b = 10.0;    ///< integral gain [1/s]
  double k1b = 1300.0;  ///< [1/s]
  double k2b = 6000.0;  ///< [1/s]
  double k3b = 120.0;   ///< [1/s]
  double load_force_N = 1000.0;  ///< F_L in x3d (the paper: 1000 N)

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.k0b, {"k0b", "1/s", "integral gain of (72) (printed: 10)"}, non_negative());
    v.number(self.k1b, {"k1b", "1/s", "gain k1b of (72) (printed: 1300)"}, positive());
    v.number(self.k2b, {"k2b", "1/s", "gain k2b of (72) (printed: 6000)"}, positive());
    v.number(self.k3b, {"k3b", "1/s", "gain k3b of (72) (printed: 120)"}, positive());
    v.number(self.load_force_N, {"load_force_N", "N", "the load F_L that (72) compensates (a4 F_L)"}, finite());
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

/// The state (72) is evaluated at.
struct ConventionalBacksteppingState {
  double x1 = 0, x2 = 0, x3 = 0;  ///< position [m], velocity [m/s], load pressure [Pa]
  double e0 = 0;                  ///< integral of e1 [m s]
};

/// Everything (72) computes (u_mA is the command).
struct ConventionalBacksteppingTerms {
  double e1 = 0, e2 = 0, e3 = 0;
  double x2d = 0, x3d = 0;
  double dx2d = 0, dx3d = 0;  ///< [B1], [B2]
  double accel = 0;           ///< model acceleration A
  double numerator = 0;       ///< N of (72)
  double u_mA = 0;
};

/// Evaluates (72) with the nominal coefficients c.
[[nodiscard]] ConventionalBacksteppingTerms conventional_backstepping_law(
    const model::Coefficients& c, const ConventionalBacksteppingGains& g, const ConventionalBacksteppingState& x,
    const ReferenceSample& ref) noexcept;

enum class PressureSource {
  Sensor,    ///< AxisInput::load_pressure_Pa (must be finite)
  Observer,  ///< DiscreteHgeso estimate (a1 z1 + a2 z2 + z3 + a4 F_L)/a3
};

/// The options of (72) besides its gains, described once (backstepping.* and the C ABI's fields).
/// D is double or const double, P PressureSource or const PressureSource.
template <class V, class D, class P>
void describe_backstepping_options(V& v, D& velocity_filter_rad_s, P& pressure, D& observer_bandwidth_rad_s) {
  using namespace param;
  v.number(velocity_filter_rad_s,
           {"velocity_filter_rad_s", "rad/s", "low-pass on the forward-difference velocity (the printed controller: off)"},
           non_negative("0 = off"));
  v.choice(pressure,
           {"pressure", "-",
            "load pressure x3 of (72): the pressure sensor (sensors.pressure; C ABI: input.load_pressure_Pa) or the HGESO"},
           Choices<PressureSource>{{{"sensor", PressureSource::Sensor}, {"observer", PressureSource::Observer}}});
  v.number(observer_bandwidth_rad_s,
           {"observer_bandwidth_rad_s", "rad/s",
            "bandwidth of the discrete HGESO that estimates x3 (backstepping.pressure = \"observer\")"},
           positive());
}

struct ConventionalBacksteppingParams {
  AxisSettings axis{};                      ///< Ts, stroke, rated current, fault policy
  model::PlantParams plant{};               ///< nominal plant (the controller's model)
  ConventionalBacksteppingGains gains{};
  ReferenceParams reference{};
  double velocity_filter_rad_s = 0.0;       ///< w_f of the velocity low-pass; 0 = off (as printed)
  PressureSource pressure_source = PressureSource::Sensor;
  DiscreteHgesoParams observer{};           ///< used with PressureSource::Observer (at axis Ts)
  [[nodiscard]] std::string validate() const;
};

/// The documented variant for a 1 kHz loop (docs/baselines.md): the printed k0b, k1b, k3b, with
/// k2b = 1500 (k2b Ts = 1.5 instead of 6) and the differenced velocity low-pass filtered at
/// 300 rad/s. Everything else in `p` is kept.
[[nodiscard]] ConventionalBacksteppingParams sampled_1khz_variant(ConventionalBacksteppingParams p) noexcept;

/// sampled_1khz_variant() with a working integral: k0b = 1e5 instead of 10. The printed k0b puts
/// the integral mode of e1'' + k1b e1' + k0b e1 = .. at -k0b/k1b = -0.008 rad/s, i.e. no integral
/// action; k0b = 1e5 puts it at -82 rad/s (the other root at -1218 rad/s). The fairly tuned
/// baseline of docs/baselines.md.
[[nodiscard]] ConventionalBacksteppingParams tuned_1khz_variant(ConventionalBacksteppingParams p) noexcept;

class ConventionalBackstepping final : public SampledController<ConventionalBackstepping>,
                                       public TunableController<ConventionalBacksteppingParams> {
 public:
  /// Throws std::invalid_argument with params.validate() if it is not empty.
  explicit ConventionalBackstepping(const ConventionalBacksteppingParams& params);
  /// x1 (position used), x2 (velocity estimate), x3 (pressure used); k_d = 0.
  [[nodiscard]] std::span<const DiagnosticInfo> diagnostics() const noexcept override;
  [[nodiscard]] const ConventionalBacksteppingParams& params() const noexcept { return p_; }
  [[nodiscard]] const ConventionalBacksteppingTerms& last_terms() const noexcept { return terms_; }

 private:
  EHS_RT_SAMPLED_LAW_HOOKS(ConventionalBackstepping);
  EHS_RT_RUNTIME_PARAMS_HOOKS(ConventionalBacksteppingParams);

  /// The pending slot of a run-time change: the parameters, coefficients and observer design.
  struct Prepared {
    ConventionalBacksteppingParams p;
    model::Coefficients c;
    std::optional<DiscreteHgeso> observer;
  };
  Prepared prepared_;
  PressureSource pressure_source_;  ///< fixed for the controller's life (the guard's pressure rule)
  ConventionalBacksteppingParams p_;
  model::Coefficients c_;
  DiscreteHgeso observer_;
  ConventionalBacksteppingTerms terms_{};
  double y_prev_ = 0.0, v_filt_ = 0.0, e0_ = 0.0;
  double dt_ = 0.0;                          ///< interval to the previous good sample (0 at start)
  double x1_ = 0.0, v_ = 0.0, x3_ = 0.0;     ///< the state (72) was last evaluated at
};

}  // namespace ehs::rt

// SPDX-License-Identifier: BSD-3-Clause
// Sampled-data closed loop: the true plant (1)-(6), (33) and the servo-valve
// spool integrated together between samples, any rt::AxisController stepped at its own sample
// time Ts, and zero-order hold on the current command:
//
//   at t_k = k Ts:  y_k = ADC(x1 + n),  p_k = ADC_P(P_L + n_p)          (sensors.hpp)
//                   controller.step({t_k, y_k, p_k}) -> u_c,k
//                   u_k = SAT(DAC(u_c,k))  applied on [t_k, t_k+1)        (or u_k-1 with a
//                                                                          one-sample delay)
//   on [t_k, t_k+1): d/dt (x, spool) = f(x, spool, u_k, t), embedded Runge-Kutta with error control
//
// The integration state is scaled per component (as in the continuous loop), so one absolute
// tolerance means the same for metres, pascals and milliamperes. Steps end exactly on the sample
// instants; the step size is carried from one interval to the next.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

#include "ehs/sim/sampled_settings.hpp"
#include "ehs/model/plant_params.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/sim/run_budget.hpp"
#include "ehs/sim/recorder.hpp"
#include "ehs/sim/sensors.hpp"
#include "ehs/sim/true_plant.hpp"
#include "ehs/sim/two_chamber.hpp"
#include <optional>

namespace ehs::sim {


/// Typical magnitudes of (x1 [m], x2 [m/s], x3 [Pa], i [mA], di/dt [mA/s]); the integrator
/// works on x / scale.
inline constexpr std::array<double, 5> kSampledScale{0.02, 0.1, 1.0e6, 10.0, 1.0e4};
/// The same for the two-chamber plant: (x, v, p_A, p_B, i, di/dt).
inline constexpr std::array<double, 6> kChamberScale{0.02, 0.1, 1.0e6, 1.0e6, 10.0, 1.0e4};

/// Everything a sampled run needs besides the controller. The sample time is the controller's.
struct SampledLoopSpec {
  model::PlantParams nominal;      ///< for the true z4 (nominal alpha, beta) and the pressure ADC range
  model::PlantParams true_params;  ///< the simulated plant
  FrictionParams friction;
  LoadParams load;
  PlantState x0{0.0, 0.0, 0.0};    ///< plant state at t = 0 (docs/paper-deviations.md item 6); the spool starts at rest, i = 0
  double duration_s = 4.0;
  bool computation_delay = false;  ///< true: the command computed at sample k is applied at k + 1 (0 before)
  int delay_samples = 0;           ///< further whole samples between the controller and the valve (fieldbus)
  TruePlantSettings true_plant;    ///< which plant is simulated; the two-chamber plant's settings
  PositionSensorParams position_sensor;
  PressureSensorParams pressure_sensor;
  ValveDriveParams valve_drive;
  SpoolParams spool;
  std::uint64_t seed = 1;          ///< noise seed: same seed, same run, bit for bit
  double stroke_m = 0.043;         ///< |x1| beyond this stops the run
  SampledIntegration integration;
  /// Every sample is one TraceRow in memory: more than this many (duration / Ts + 1) is refused.
  std::int64_t max_trace_rows = 1'000'000;
  /// Empty if valid; else the first problem, naming the setting and the rule.
  [[nodiscard]] std::string validate() const;
};

/// The continuous part of the loop: true plant + spool under a held coil current.
class SampledPlant {
 public:
  /// Throws std::invalid_argument if the spec is invalid. Starts at t = 0, x = spec.x0, spool at rest.
  explicit SampledPlant(const SampledLoopSpec& spec);

  /// Holds the coil current u_mA from time_s() to t_end_s and integrates. Returns false if the
  /// run must stop (non-finite state, |x1| > stroke, |P_L| >= P_s of the true plant, step-size
  /// underflow; the two-chamber plant: through an end stop by more than stop_margin_m()): the
  /// state is then the one where that was found, and stop_reason() says why.
  bool advance(double u_mA, double t_end_s);

  [[nodiscard]] double time_s() const noexcept { return t_; }
  /// (x1, x2, P_L); for the two-chamber plant P_L = p_A - area_ratio p_B.
  [[nodiscard]] PlantState state() const noexcept;
  /// The two-chamber plant's (x, v, p_A, p_B); only with a two-chamber plant.
  [[nodiscard]] ChamberState chamber_state() const noexcept;
  [[nodiscard]] bool two_chamber() const noexcept { return chambers_.has_value(); }
  /// The end-stop force at the current state for valve current i (0 for the load-pressure plant).
  [[nodiscard]] double stop_force_N(double i_mA) const noexcept;
  /// True z1..z4 at the current state for the valve current i (the spool's output).
  [[nodiscard]] std::array<double, 4> normal_form(double i_mA, const model::Coefficients& nominal) const noexcept;
  /// Two-chamber plant: how far beyond an end stop the piston may go before the run stops [m].
  [[nodiscard]] double stop_margin_m() const noexcept { return stop_margin_m_; }
  /// The current that reaches the flow equation (1): the spool output, or u_mA for order 0.
  [[nodiscard]] double valve_current_mA(double u_mA) const noexcept;
  /// Spool state (i [mA], di/dt [mA/s]); zeros for order 0.
  [[nodiscard]] std::array<double, 2> spool_state() const noexcept;
  [[nodiscard]] const TruePlant& plant() const noexcept { return plant_; }
  [[nodiscard]] const std::string& stop_reason() const noexcept { return why_; }
  [[nodiscard]] const RunStats& stats() const noexcept { return stats_; }

 private:
  /// The integration on the first N scaled states: 3 (ideal spool), 4 (first order), 5 (second order).
  template <std::size_t N, bool Fehlberg78>
  bool advance_n(double u_mA, double t_end_s);
  template <std::size_t N, bool Fehlberg78>
  bool advance_chambers(double u_mA, double t_end_s);
  template <std::size_t N, bool Fehlberg78, class Rhs, class Scale, class Check>
  bool integrate(Rhs&& rhs, const Scale& scale, Check&& check, double t_end_s);

  TruePlant plant_;
  std::optional<TwoChamberPlant> chambers_;
  double stop_margin_m_ = 0.0;
  SpoolParams spool_;
  double omega_ = 0.0;
  double stroke_m_;
  double Ps_;
  SampledIntegration tol_;
  std::array<double, 6> q_{};  ///< scaled: (x1, x2, x3, spool) or (x, v, p_A, p_B, spool)
  double t_ = 0.0;
  double dt_;
  std::string why_;
  RunStats stats_;
  RunBudget budget_;
  std::string budget_why_;
};

/// Runs the sampled loop for spec.duration_s with one TraceRow per sample t_k = k Ts,
/// k = 0 .. floor(duration / Ts). The controller is reset() first. Row k holds the true state at
/// t_k, u = the current applied to the valve coil on [t_k, t_k+1) (after DAC, saturation and
/// delay), the true z1..z4 at t_k (z4 relative to that u, so spool lag is part of d, as an
/// observer sees it), the controller's reference, estimates and k_d, and y = the measured position.
/// A controller Status < 0 does not stop the run; it is counted in stats.rejected_samples.
/// Throws std::invalid_argument on invalid settings (including a controller sample time that is
/// not finite, <= 0 or > duration). Divergence ends the run with status Diverged and a message
/// naming time and state. `recording` chooses which samples are kept in the trace (default: all)
/// and where every sample is streamed (see Recording).
[[nodiscard]] RunResult simulate_sampled(const SampledLoopSpec& spec, rt::AxisController& controller,
                                         const Recording& recording = {});

}  // namespace ehs::sim

// SPDX-License-Identifier: BSD-3-Clause
// The interface of every sampled position controller in the real-time core (the proposed
// HGESO + nonlinear-gain backstepping, and the baselines), in the spirit of ruckig:
// construct from validated parameters (throws at setup), then `step(input, output)` returns a
// Status every sample and never throws, never allocates, never writes NaN to the output.
//
// Every controller is a SampledController<Law> (sampled_controller.hpp): the guard, the fault
// policy, the saturation and the status precedence below are written once there; a law supplies
// only its initialise / observe / predict_only / command steps and its diagnostics.
//
// Fault policy, shared by all controllers (implemented once, in SampleGuard):
//   - A sample whose position is NaN/Inf, or beyond the configured stroke, or whose time stamp
//     does not advance, is rejected with a named negative Status. The controller's state is not
//     updated from it (observers only predict). The current is held at the last good value for
//     the first rejected sample, then decays to zero as exp(-t_fault / fault_decay_s).
//   - The first good sample after a fault gives Status::Recovered and normal control resumes.
//     After more than `reinit_after_faults` consecutive rejected samples the observer is
//     re-initialised from the next good sample, as at start-up.
//   - Start-up: the first good sample initialises the observer at (y, 0, 0, 0)
//     (docs/paper-deviations.md), so there is no observer peaking.
//
// Status precedence (one status per sample; the first that applies, for every controller):
//   1. a rejected sample: its negative status (SampleGuard's order: NonFinitePosition,
//      OutOfStroke, TimeNotAdvancing, TimeJump, NonFinitePressure);
//   2. Disabled: the host disabled the axis (the output is 0 whatever the law computed);
//   3. NonFiniteCommand: the law produced NaN (the held current was applied) - an error is never
//      masked by an event;
//   4. Recovered: the first good sample after rejected ones;
//   5. LateSample, then EarlySample: the sample's interval was off the nominal period;
//   6. Saturated: the command was clipped (to the rated current, or by the law's own limits);
//   7. Ok.
#pragma once

#include "ehs/model/describe.hpp"

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <span>
#include <string>
#include <string_view>

namespace ehs::rt {

/// Non-negative: a command was computed from this sample. Negative: the sample was rejected.
enum class Status : std::int32_t {
  Ok = 0,
  Saturated = 1,          ///< command computed, then clipped to the rated current
  Recovered = 2,          ///< first good sample after one or more rejected ones
  LateSample = 3,         ///< accepted; the interval was longer than 1.5 periods (missed cycles)
  EarlySample = 4,        ///< accepted; the interval was shorter than 0.5 periods
  Disabled = 5,           ///< the host disabled the axis: output 0, the observer keeps tracking
  NonFinitePosition = -1, ///< y is NaN or Inf
  OutOfStroke = -2,       ///< |y| beyond the stroke
  TimeNotAdvancing = -3,  ///< time stamp <= previous accepted time stamp (or non-finite)
  NonFinitePressure = -4, ///< a supplied load pressure is NaN/Inf (only where it is used)
  NonFiniteCommand = -5,  ///< the law produced NaN (internal error); the held current was applied and the law is re-initialised at the next good sample
  TimeJump = -6,          ///< the time stamp is more than 10.5 periods after the last accepted one
};

[[nodiscard]] constexpr bool is_error(Status s) noexcept { return static_cast<std::int32_t>(s) < 0; }
[[nodiscard]] const char* status_name(Status s) noexcept;

/// The precedence of the header comment, for a good sample: `guard` is the guard's verdict
/// (Ok, Recovered, LateSample or EarlySample), `command` the saturation's (Ok, Saturated or
/// NonFiniteCommand).
[[nodiscard]] constexpr Status combine_status(Status guard, Status command) noexcept {
  if (is_error(command)) return command;
  if (guard != Status::Ok) return guard;
  return command;
}

/// The settings every sampled controller shares: one axis, one sample time.
struct AxisSettings {
  static constexpr double kMinSampleTime_s = 1e-6;  ///< plausible range of Ts: 1 MHz ..
  static constexpr double kMaxSampleTime_s = 1.0;   ///< .. 1 Hz
  double sample_time_s = 1e-3;     ///< Ts, the nominal sample period [s]
  double stroke_m = 0.043;         ///< a sample with |y| > stroke_m is rejected as out of stroke [m]
  double rated_current_mA = 50.0;  ///< saturation of the valve command [mA]
  double fault_decay_s = 0.02;     ///< fault policy: decay time constant of the held current [s]
  int reinit_after_faults = 20;    ///< fault policy: re-initialise after more consecutive faults

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.sample_time_s, {"sample_time_s", "s", "controller sample time Ts (sampled mode)"},
             closed(kMinSampleTime_s, kMaxSampleTime_s, "<= sim.duration_s"));
    v.number(self.stroke_m, {"stroke_m", "m",
                        "stroke: a sample with |y| beyond it is a fault; the simulation stops when |x1| exceeds it "
                        "(the rig: +-0.043 m)"},
             positive());
    v.number(self.rated_current_mA, {"rated_current_mA", "mA", "the controller's command saturation"}, positive());
    v.number(self.fault_decay_s, {"fault_decay_s", "s", "fault policy: decay time constant of the held current"},
             positive());
    v.integer(self.reinit_after_faults,
              {"reinit_after_faults", "-", "fault policy: re-initialise the observer after more consecutive faults than this"},
              at_least(0.0));
  }
  /// Empty if valid; otherwise the first problem naming prefix + the field, the rule and the value.
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

/// What the host gives the controller every sample.
///
/// Setpoint: with setpoint_m NaN (the default) the controller follows its built-in reference
/// (ReferenceParams). With setpoint_m finite the setpoint is streamed: the given derivatives are
/// used as they are, and every derivative not given (NaN) comes from setpoint_shaper.hpp, which
/// runs on setpoint_m: the cubic fit over the last 8 samples (reference.shaper_bandwidth_rad_s =
/// inf, the default) or the shaper w^4/(s+w)^4 at a finite bandwidth. It starts bumplessly (from the current built-in reference sample, or from (y, 0, 0, 0)
/// at start-up) when streaming begins. A streamed setpoint_m beyond +-axis.stroke_m is clamped to
/// the stroke (the axis cannot go there; 1e308 would overflow the shaper), and a setpoint whose
/// given derivatives are not finite is never used: reference_m is always finite.
/// Enable: `enabled = false` gives 0 mA and Status::Disabled while the observer keeps tracking;
/// on enabling, the command continues from the last output (0) and the difference to the law's
/// command decays as exp(-t / axis.fault_decay_s): no jump (bumpless transfer). While disabled a
/// streamed setpoint's shaper is held at the measured position at rest, so after enabling the
/// setpoint moves from where the axis is to the stream (with the built-in reference, which is a
/// function of time, only the command is bumpless).
struct AxisInput {
  static constexpr double kNotGiven = std::numeric_limits<double>::quiet_NaN();
  double time_s = 0.0;
  double position_m = 0.0;
  double load_pressure_Pa = kNotGiven;
  double setpoint_m = kNotGiven;
  double setpoint_velocity_m_s = kNotGiven;
  double setpoint_acceleration_m_s2 = kNotGiven;
  double setpoint_jerk_m_s3 = kNotGiven;
  bool enabled = true;

  /// The fields, once: the C ABI's ehs_rt_input and its mapping are generated from this
  /// (tools/gen_c_abi.cpp; a new field goes at the end). The rules are what a host must give;
  /// step() does not run param::check: it checks the sample itself and answers a broken rule with
  /// its status (header comment). Any non-finite value of an optional field counts as not given.
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.time_s, {"time_s", "s", "sample time stamp; one that is not finite or does not increase: time_not_advancing"},
             finite());
    v.number(self.position_m, {"position_m", "m", "measured piston position y; beyond +-stroke_m: out_of_stroke"},
             finite("else non_finite_position"));
    v.number(self.load_pressure_Pa, {"load_pressure_Pa", "Pa", "measured load pressure x3 (used by (72) with a sensor)"},
             finite_or_nan("NaN = not measured"));
    v.number(self.setpoint_m, {"setpoint_m", "m", "streamed setpoint x1d"}, finite_or_nan("NaN = the built-in reference"));
    v.number(self.setpoint_velocity_m_s, {"setpoint_velocity_m_s", "m/s", "its first derivative"},
             finite_or_nan("NaN = from the fit or the shaper"));
    v.number(self.setpoint_acceleration_m_s2, {"setpoint_acceleration_m_s2", "m/s^2", "its second derivative"},
             finite_or_nan("NaN = from the fit or the shaper"));
    v.number(self.setpoint_jerk_m_s3, {"setpoint_jerk_m_s3", "m/s^3", "its third derivative"},
             finite_or_nan("NaN = from the fit or the shaper"));
    v.flag(self.enabled, {"enabled", "-", "false (0): 0 mA and status disabled, the observer keeps tracking"});
  }
  /// describe(*this, v), for the walks that spell in.describe(v) (the C ABI's, src/rt/c_abi/).
  template <class V>
  void describe(V& v) {
    describe(*this, v);
  }
};

/// One diagnostic value of a controller: fixed name, unit and meaning.
struct DiagnosticInfo {
  std::string_view name;
  std::string_view unit;
  std::string_view meaning;
};

/// The most diagnostics any controller has (AxisOutput::diagnostics is this long).
inline constexpr std::size_t kMaxDiagnostics = 6;

/// What the controller returns every sample. Always finite.
struct AxisOutput {
  double current_mA = 0.0;   ///< valve command, within +-rated current
  double reference_m = 0.0;  ///< the setpoint x1d at this sample
  /// The controller's diagnostics, in the order of AxisController::diagnostics() (entries
  /// beyond its count are 0).
  std::array<double, kMaxDiagnostics> diagnostics{};
  /// The first four diagnostics (0 beyond the controller's count), kept for the simulator's
  /// trace columns z1_hat..z4_hat; for the proposed controller (z1, z2, z3, d) estimates.
  double z_hat[4] = {0, 0, 0, 0};
  double k_d = 0.0;          ///< nonlinear gain used (proposed controller; 0 for the others)
  Status status = Status::Ok;
};

/// Abstract sampled controller. Implementations are final classes with fixed-size state.
class AxisController {
 public:
  virtual ~AxisController() = default;
  virtual Status step(const AxisInput& in, AxisOutput& out) noexcept = 0;
  virtual void reset() noexcept = 0;
  [[nodiscard]] virtual double sample_time_s() const noexcept = 0;
  /// Names, units and meanings of AxisOutput::diagnostics (static for each controller type;
  /// for LADRC it depends on the order). Every controller of the core overrides it; the default
  /// (none) is for hosts' own test controllers.
  [[nodiscard]] virtual std::span<const DiagnosticInfo> diagnostics() const noexcept { return {}; }
};

}  // namespace ehs::rt

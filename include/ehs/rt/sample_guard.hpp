// SPDX-License-Identifier: BSD-3-Clause
// SampleGuard: the fault policy of axis_controller.hpp, implemented once for every sampled
// controller (the proposed HGESO controller and the baselines).
//
// Use, per sample (all noexcept, no allocation):
//
//   const Status s = guard.check(in);          // Ok, Recovered, or a negative (rejected) Status
//   if (is_error(s)) {                         // rejected: do not update from this sample
//     out.current_mA = guard.safe_output();    //   held, then decaying current (see below)
//     ...  observers only predict with out.current_mA ...
//     return s;
//   }
//   if (guard.first_sample() || guard.needs_reinit()) { ... initialise observer from in ... }
//   double i = <control law>;
//   const Status sat = guard.saturate(i);      // clip to +-rated_current_mA -> Ok / Saturated
//   guard.accept(i);                           // i is now the last good (applied) current
//   return combine_status(s, sat);             // the precedence of axis_controller.hpp
//
// Rules:
//   - check() rejects, in this order: non-finite position (NonFinitePosition); |y| > stroke_m
//     (OutOfStroke); a non-finite time stamp or one <= the last accepted time stamp
//     (TimeNotAdvancing); an interval to the last accepted time stamp longer than
//     kMaxIntervalPeriods sample periods (TimeJump: a glitch of the host's clock); when
//     `pressure_used`, a non-finite load pressure (NonFinitePressure).
//     The time stamp of a rejected sample is not recorded, so one bad time stamp costs one
//     sample, never more.
//   - A moved time base is adopted, not fought: after more than reinit_after_faults consecutive
//     samples rejected for their (finite) time stamp alone, the next sample with a finite
//     time stamp is accepted whatever its time, as a restart (Recovered, needs_reinit()), so a
//     host whose clock was reset or jumped for good is never locked out.
//   - A good sample's timing: the interval to the last good sample is on time within
//     [kEarlyPeriods, kLatePeriods] periods (Ok); longer is LateSample (missed cycles), shorter is
//     EarlySample. Both are accepted; the laws propagate over the actual interval
//     (sampled_controller.hpp). Recovered takes precedence over both.
//   - safe_output() on the n-th consecutive rejected sample (n = 1, 2, ...) returns
//     i_last_good * exp(-t_fault / fault_decay_s) with t_fault = (n - 1) * sample_time_s: the
//     first rejected sample holds the last good current, then it decays to zero. The fault time is
//     counted in nominal sample periods because the time stamps of bad samples cannot be trusted.
//     Before any good sample the safe current is 0.
//   - The first good sample after faults gives Recovered. If more than reinit_after_faults
//     consecutive samples were rejected, needs_reinit() is true for that sample (until accept()).
//   - first_sample() is true from construction/reset() until the first accept().
//   - saturate() clips to +-rated_current_mA (Saturated); a non-finite command (which a correct
//     law never produces) is replaced by the safe current and reported as NonFiniteCommand.
// SampledController (sampled_controller.hpp) is the only user in the library; it follows
// exactly the sequence above.
// Real-time core: standard library only.
#pragma once

#include <cmath>
#include <string>

#include "ehs/rt/axis_controller.hpp"

namespace ehs::rt {

/// The fault policy's settings are the axis settings (axis_controller.hpp).
using SampleGuardParams = AxisSettings;

class SampleGuard {
 public:
  SampleGuard() = default;
  /// Assumes p.validate() is empty. With `pressure_used`, a non-finite load pressure is a fault.
  explicit SampleGuard(const AxisSettings& p, bool pressure_used = false) noexcept
      : p_(p), pressure_used_(pressure_used) {}

  /// Timing classes of a good sample, in sample periods (header comment).
  static constexpr double kEarlyPeriods = 0.5;
  static constexpr double kLatePeriods = 1.5;
  /// A longer interval than this many periods is rejected as TimeJump.
  static constexpr double kMaxIntervalPeriods = 10.5;

  /// Classifies the sample; see the header comment. Records the time stamp of a good sample.
  Status check(const AxisInput& in) noexcept {
    Status s = Status::Ok;
    const bool adopt_time = time_faults_ > p_.reinit_after_faults;  // the time base has moved
    const bool finite_time = std::isfinite(in.time_s);
    const bool timed = has_time_ && !adopt_time;
    if (!std::isfinite(in.position_m)) {
      s = Status::NonFinitePosition;
    } else if (std::fabs(in.position_m) > p_.stroke_m) {
      s = Status::OutOfStroke;
    } else if (!finite_time || (timed && !(in.time_s > last_time_s_))) {
      s = Status::TimeNotAdvancing;
    } else if (timed && in.time_s - last_time_s_ > kMaxIntervalPeriods * p_.sample_time_s) {
      s = Status::TimeJump;
    } else if (pressure_used_ && !std::isfinite(in.load_pressure_Pa)) {
      s = Status::NonFinitePressure;
    }
    if (is_error(s)) {
      if (faults_ < kFaultCountCap) ++faults_;
      const bool time_fault = finite_time && (s == Status::TimeNotAdvancing || s == Status::TimeJump);
      if (time_fault && time_faults_ < kFaultCountCap) ++time_faults_;
      return s;
    }
    const bool restart = !timed;
    prev_time_s_ = restart ? in.time_s : last_time_s_;
    last_time_s_ = in.time_s;
    has_time_ = true;
    reinit_ = faults_ > p_.reinit_after_faults;
    const bool recovered = faults_ > 0;
    faults_ = 0;
    time_faults_ = 0;
    if (recovered) return Status::Recovered;
    if (restart) return Status::Ok;
    const double interval = last_time_s_ - prev_time_s_;
    if (interval > kLatePeriods * p_.sample_time_s) return Status::LateSample;
    if (interval < kEarlyPeriods * p_.sample_time_s) return Status::EarlySample;
    return Status::Ok;
  }

  /// The current to apply on a rejected sample (call once per rejected sample, after check()).
  double safe_output() noexcept {
    const double t_fault = faults_ > 0 ? static_cast<double>(faults_ - 1) * p_.sample_time_s : 0.0;
    applied_mA_ = last_good_mA_ * std::exp(-t_fault / p_.fault_decay_s);
    return applied_mA_;
  }

  /// Clips current_mA to +-rated_current_mA. Ok if inside, Saturated if clipped,
  /// NonFiniteCommand (current_mA replaced by the held current) if it was NaN/Inf.
  Status saturate(double& current_mA) const noexcept {
    if (!std::isfinite(current_mA)) {
      if (std::isinf(current_mA)) {
        current_mA = std::copysign(p_.rated_current_mA, current_mA);
        return Status::Saturated;
      }
      current_mA = last_good_mA_;
      return Status::NonFiniteCommand;
    }
    if (current_mA > p_.rated_current_mA) {
      current_mA = p_.rated_current_mA;
      return Status::Saturated;
    }
    if (current_mA < -p_.rated_current_mA) {
      current_mA = -p_.rated_current_mA;
      return Status::Saturated;
    }
    return Status::Ok;
  }

  /// Records the (saturated) command of a good sample as the last good and applied current.
  void accept(double current_mA) noexcept {
    last_good_mA_ = current_mA;
    applied_mA_ = current_mA;
    started_ = true;
    reinit_ = false;
  }

  /// Back to the state after construction.
  void reset() noexcept { *this = SampleGuard(p_, pressure_used_); }
  /// New settings (a run-time change of parameters), keeping the state (fault counters, times,
  /// currents). Assumes p.validate() is empty and p.sample_time_s is unchanged.
  void set_params(const AxisSettings& p) noexcept { p_ = p; }

  [[nodiscard]] bool first_sample() const noexcept { return !started_; }
  [[nodiscard]] bool needs_reinit() const noexcept { return reinit_; }
  [[nodiscard]] int consecutive_faults() const noexcept { return faults_; }
  [[nodiscard]] double last_good_current_mA() const noexcept { return last_good_mA_; }
  /// The current most recently returned by safe_output() or passed to accept().
  [[nodiscard]] double applied_current_mA() const noexcept { return applied_mA_; }
  /// Time stamp of the last good sample, and the interval to the good sample before it
  /// (0 for the first good sample).
  [[nodiscard]] double last_time_s() const noexcept { return last_time_s_; }
  [[nodiscard]] double last_interval_s() const noexcept { return last_time_s_ - prev_time_s_; }
  [[nodiscard]] const AxisSettings& params() const noexcept { return p_; }
  [[nodiscard]] bool pressure_used() const noexcept { return pressure_used_; }

 private:
  AxisSettings p_{};
  bool pressure_used_ = false;
  double last_good_mA_ = 0.0;
  double applied_mA_ = 0.0;
  double last_time_s_ = 0.0;
  double prev_time_s_ = 0.0;
  static constexpr int kFaultCountCap = 1 << 30;  ///< counters saturate (no overflow in years)
  int faults_ = 0;
  int time_faults_ = 0;  ///< consecutive rejections for a finite time stamp (TimeNotAdvancing/TimeJump)
  bool has_time_ = false;
  bool started_ = false;
  bool reinit_ = false;
};

}  // namespace ehs::rt

// SPDX-License-Identifier: BSD-3-Clause
// SampledController<Law>: the one frame of every sampled controller of the real-time core.
// The guard, the fault policy, the saturation and the status precedence of axis_controller.hpp
// are written here once; a law (the proposed controller, (72), PID, LADRC) supplies only what
// differs, as private member functions reached through CRTP (no virtual call per hook):
//
//   void law_reset() noexcept                          back to the state before the first sample
//   void initialise(const AxisInput& in) noexcept      first good sample, or after a long fault
//   void observe(const AxisInput& in, double u_applied_mA, double interval_s) noexcept
//                                                      a good sample: update observers/filters
//                                                      with the current applied over the period
//                                                      that ended, interval_s long
//   void predict_only(double u_applied_mA) noexcept    a rejected sample (after start-up):
//                                                      observers only predict
//   LawCommand command(const AxisInput& in, const Setpoint& sp, double u_applied_mA) noexcept
//                                                      the unclipped command of a good sample
//   void write_diagnostics(double* d) const noexcept   its diagnostics() values, in order
//
// step(), per sample:
//   1. SampleGuard::check(in); rejected: predict_only(u applied), the guard's safe current;
//   2. good: initialise(in) at start-up / after more than reinit_after_faults faults, else
//      observe(in, u applied, interval since the last good sample); command(in, setpoint, u);
//      saturation at +-rated_current_mA; status by combine_status() (axis_controller.hpp);
//   3. the setpoint, the diagnostics (also into z_hat) and k_d are written; every field finite.
//      On a rejected sample (whose time stamp cannot be trusted) reference_m is the setpoint of
//      the last accepted sample; a non-finite setpoint is never written (the last finite one is).
//      A streamed setpoint_m beyond +-stroke_m is clamped to the stroke, and so is the setpoint
//      the fit (or the shaper) makes of a position-only stream.
// A law declares its hooks with EHS_RT_SAMPLED_LAW_HOOKS(Class) and checks its settings with
// checked(params) in its constructor.
//
// Parameters at run time (docs/realtime-core.md, "Parameters at run time"):
//   prepare_params(p)   NOT real-time (may allocate, catches every exception): validates p
//                       (p.validate(), the rules of what may change at run time), computes every
//                       derived quantity (the law's discrete observer gains at Ts, its k_d bound,
//                       the shaper's discretisation) into a pending slot of fixed size, and
//                       publishes it. A refused change leaves everything as it was and says why
//                       (the message names the field, the rule and the value).
//   step()              at its start, if a change is published: copies the pending slot into the
//                       running settings (plain copies of fixed-size members, no allocation),
//                       keeping every state (observer estimates, integrators, shaper, guard).
// The handoff is a single-producer/single-consumer slot guarded by one std::atomic (lock-free):
// the producer writes the slot only while it is free and then marks it ready (release); step()
// reads it only while it is ready (acquire) and then frees it (release). So one non-real-time
// thread may call prepare_params() while another calls step(), without a lock. A second change
// prepared before step() took the first is refused as Busy (nothing is overwritten).
// A law with run-time parameters derives from TunableController<Params> (tunable_controller.hpp:
// the interface a host holds it by, e.g. the C ABI), declares EHS_RT_RUNTIME_PARAMS_HOOKS(Params)
// (which implements prepare_params and params_pending on the frame's handoff) and supplies
//   std::string law_prepare(const Params& p)   non-RT: its own rules, its derived quantities into
//                                              its pending slot; may throw
//   void law_adopt() noexcept                  RT: the pending slot into its running settings
// Real-time core: standard library only; step() never throws, never allocates.
#pragma once

#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "ehs/rt/axis_controller.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/rt/sample_guard.hpp"
#include "ehs/rt/setpoint_shaper.hpp"
#include "ehs/rt/tunable_controller.hpp"

namespace ehs::rt {

/// What a law's command() returns.
struct LawCommand {
  double current_mA = 0.0;  ///< unclipped command
  bool clipped = false;     ///< the law clipped it itself (its own limits): reported as Saturated
  double k_d = 0.0;         ///< the nonlinear gain used (proposed controller), else 0
};

/// The setpoint of the sample being processed: x1d and its derivatives at the sample's time
/// stamp, and the setpoint a short time ahead (for a law evaluated at a later instant): the
/// built-in reference evaluated there, or a streamed setpoint extrapolated with its derivatives
/// (cubic Taylor polynomial).
class Setpoint {
 public:
  /// reference = nullptr: a streamed setpoint.
  Setpoint(const Reference* reference, double t_s, const ReferenceSample& now) noexcept
      : ref_(reference), t_s_(t_s), now_(now) {}
  [[nodiscard]] const ReferenceSample& now() const noexcept { return now_; }
  /// The setpoint h_s seconds after the sample.
  [[nodiscard]] ReferenceSample ahead(double h_s) const noexcept {
    if (ref_ != nullptr) return ref_->at(t_s_ + h_s);
    const ReferenceSample& s = now_;
    return {s.r + h_s * (s.rd + h_s * (0.5 * s.rdd + h_s * s.rddd / 6.0)), s.rd + h_s * (s.rdd + 0.5 * h_s * s.rddd),
            s.rdd + h_s * s.rddd, s.rddd};
  }

 private:
  const Reference* ref_;
  double t_s_;
  ReferenceSample now_;
};

/// Returns p if p.validate() is empty, else throws std::invalid_argument with its message; for
/// member initialiser lists, so that no member is built from unchecked settings.
template <class Params>
const Params& checked(const Params& p) {
  if (std::string e = p.validate(); !e.empty()) throw std::invalid_argument(e);
  return p;
}

/// The flag of the single-slot handoff (header comment): an atomic that copies as its value, so
/// that a controller stays copyable.
class HandoffFlag {
 public:
  static constexpr std::uint8_t kFree = 0, kReady = 1;
  HandoffFlag() noexcept = default;
  HandoffFlag(const HandoffFlag& o) noexcept : v_(o.v_.load(std::memory_order_acquire)) {}
  HandoffFlag& operator=(const HandoffFlag& o) noexcept {
    v_.store(o.v_.load(std::memory_order_acquire), std::memory_order_release);
    return *this;
  }
  [[nodiscard]] bool ready() const noexcept { return v_.load(std::memory_order_acquire) == kReady; }
  void publish() noexcept { v_.store(kReady, std::memory_order_release); }
  void release() noexcept { v_.store(kFree, std::memory_order_release); }

 private:
  std::atomic<std::uint8_t> v_{kFree};
  static_assert(std::atomic<std::uint8_t>::is_always_lock_free);
};

/// Declares the run-time parameter hooks of a law (header comment), with its parameter type, and
/// implements its TunableController<ParamsType> interface on the frame's handoff; put it in the
/// class's private section next to EHS_RT_SAMPLED_LAW_HOOKS.
#define EHS_RT_RUNTIME_PARAMS_HOOKS(ParamsType)                                                   \
 public:                                                                                          \
  using Params = ParamsType;                                                                      \
  ::ehs::rt::ParamsUpdate prepare_params(const ParamsType& p) override {                          \
    return this->prepare_runtime_params(p);                                                       \
  }                                                                                               \
  [[nodiscard]] bool params_pending() const noexcept override { return this->runtime_params_pending(); } \
                                                                                                  \
 private:                                                                                         \
  std::string law_prepare(const ParamsType& p);                                                   \
  void law_adopt() noexcept

/// Declares a law's hooks (the list in the header comment) in a class derived from
/// SampledController<Class>; put it in the class's private section.
#define EHS_RT_SAMPLED_LAW_HOOKS(Class)                                                      \
  friend class ::ehs::rt::SampledController<Class>;                                          \
  void law_reset() noexcept;                                                                 \
  void initialise(const ::ehs::rt::AxisInput& in) noexcept;                                  \
  void observe(const ::ehs::rt::AxisInput& in, double u_applied_mA, double interval_s) noexcept; \
  void predict_only(double u_applied_mA) noexcept;                                           \
  ::ehs::rt::LawCommand command(const ::ehs::rt::AxisInput& in, const ::ehs::rt::Setpoint& sp, \
                                double u_applied_mA) noexcept;                               \
  void write_diagnostics(double* d) const noexcept

template <class Law>
class SampledController : public AxisController {
 public:
  Status step(const AxisInput& in, AxisOutput& out) noexcept final {
    Law& law = static_cast<Law&>(*this);
    if (handoff_.ready()) adopt_pending();  // a change of parameters, at the sample boundary
    const double u_applied = guard_.applied_current_mA();  // applied over the period that ended
    const Status s = guard_.check(in);
    double k_d = 0.0;
    Status status = s;
    if (is_error(s)) {
      if (!guard_.first_sample()) law.predict_only(u_applied);
      out.current_mA = guard_.safe_output();
    } else {
      // A law whose last command was not finite cannot trust its own state: it starts again.
      const bool start = guard_.first_sample() || guard_.needs_reinit() || restart_law_;
      restart_law_ = false;
      const double interval = guard_.last_interval_s();
      if (start) {
        law.initialise(in);
      } else {
        law.observe(in, u_applied, interval);
      }
      const Setpoint sp = setpoint(in, start, interval);
      if (!in.enabled) {
        guard_.accept(0.0);  // the observer keeps tracking with the current actually applied
        out.current_mA = 0.0;
        enabled_ = false;
        status = Status::Disabled;
      } else {
        const LawCommand c = law.command(in, sp, u_applied);
        double u = c.current_mA;
        if (!enabled_) {  // bumpless enable: continue from the last output, then converge
          bumpless_mA_ = std::isfinite(u) ? u_applied - u : 0.0;
          enabled_ = true;
        } else if (bumpless_mA_ != 0.0) {
          bumpless_mA_ *= bumpless_decay_;
          if (std::fabs(bumpless_mA_) < 1e-12) bumpless_mA_ = 0.0;
        }
        if (bumpless_mA_ != 0.0) u += bumpless_mA_;
        Status sat = guard_.saturate(u);
        if (sat == Status::NonFiniteCommand) restart_law_ = true;
        if (c.clipped && sat == Status::Ok) sat = Status::Saturated;
        guard_.accept(u);
        out.current_mA = u;
        k_d = std::isfinite(c.k_d) ? c.k_d : 0.0;
        status = combine_status(s, sat);
      }
    }
    out.reference_m = last_setpoint_.r;
    out.diagnostics = {};
    law.write_diagnostics(out.diagnostics.data());
    for (double& d : out.diagnostics) {
      if (!std::isfinite(d)) d = 0.0;
    }
    for (std::size_t i = 0; i < 4; ++i) out.z_hat[i] = out.diagnostics[i];
    out.k_d = k_d;
    out.status = status;
    return status;
  }

  void reset() noexcept final {
    guard_.reset();
    last_setpoint_ = {};
    streaming_ = false;
    enabled_ = true;
    bumpless_mA_ = 0.0;
    restart_law_ = false;
    static_cast<Law&>(*this).law_reset();
  }

  [[nodiscard]] double sample_time_s() const noexcept final { return sample_time_s_; }
  [[nodiscard]] const AxisSettings& axis() const noexcept { return axis_; }
  [[nodiscard]] const SampleGuard& guard() const noexcept { return guard_; }

 protected:
  /// The law's prepare_params (EHS_RT_RUNTIME_PARAMS_HOOKS). NOT real-time: validates p,
  /// computes the derived quantities and publishes them for the next step() (header comment).
  /// p is the law's own parameter struct (Law::Params). What may not change at run time:
  /// axis.sample_time_s (everything is discretised at it), and what a law names in its own
  /// rules. Never throws.
  template <class P>
  ParamsUpdate prepare_runtime_params(const P& p) {
    static_assert(std::is_same_v<P, typename Law::Params>, "prepare_params takes the law's own parameter struct");
    static_assert(std::is_base_of_v<TunableController<P>, Law>,
                  "a law with run-time parameters derives from TunableController<Params>");
    using R = ParamsUpdate::Result;
    if (handoff_.ready()) {
      return {R::Busy, "a change prepared earlier has not been taken by step() yet (try again after the next sample)"};
    }
    try {
      if (std::string e = p.validate(); !e.empty()) return {R::Refused, e};
      if (p.axis.sample_time_s != sample_time_s_) {
        char m[160];
        std::snprintf(m, sizeof m, "axis.sample_time_s: cannot change at run time (running at %.9g s, got %.9g s; "
                      "create a new controller)", sample_time_s_, p.axis.sample_time_s);
        return {R::Refused, m};
      }
      if (std::string e = static_cast<Law&>(*this).law_prepare(p); !e.empty()) return {R::Refused, e};
      pending_axis_ = p.axis;
      pending_reference_ = Reference(p.reference);
      pending_shaper_ = SetpointShaper(p.reference.shaper_bandwidth_rad_s, sample_time_s_);
      pending_bumpless_decay_ = std::exp(-sample_time_s_ / p.axis.fault_decay_s);
    } catch (const std::exception& e) {
      return {R::Refused, e.what()};
    } catch (...) {
      return {R::Refused, "prepare_params: unknown error"};
    }
    handoff_.publish();
    return {};
  }
  /// The law's params_pending(): true from an accepted prepare_params() until the step() that takes it.
  [[nodiscard]] bool runtime_params_pending() const noexcept { return handoff_.ready(); }

  /// Assumes axis.validate() and reference.validate() are empty (the law's constructor checks).
  SampledController(const AxisSettings& axis, bool pressure_used, const ReferenceParams& reference)
      : sample_time_s_(axis.sample_time_s),
        axis_(axis),
        guard_(axis, pressure_used),
        reference_(reference),
        shaper_(reference.shaper_bandwidth_rad_s, axis.sample_time_s),
        bumpless_decay_(std::exp(-axis.sample_time_s / axis.fault_decay_s)) {}

 private:
  /// The published change (prepare_params) into the running settings; every state is kept.
  void adopt_pending() noexcept {
    axis_ = pending_axis_;
    guard_.set_params(pending_axis_);
    reference_ = pending_reference_;
    shaper_.adopt_design(pending_shaper_);
    bumpless_decay_ = pending_bumpless_decay_;
    static_cast<Law&>(*this).law_adopt();
    handoff_.release();
  }

  /// The setpoint of a good sample (AxisInput's comment); records it as last_setpoint_.
  Setpoint setpoint(const AxisInput& in, bool start, double interval_s) noexcept {
    if (!std::isfinite(in.setpoint_m)) {  // the built-in reference
      streaming_ = false;
      const ReferenceSample r = reference_.at(in.time_s);
      if (std::isfinite(r.r) && std::isfinite(r.rd) && std::isfinite(r.rdd) && std::isfinite(r.rddd)) {
        last_setpoint_ = r;
      }
      return Setpoint(&reference_, in.time_s, r);
    }
    if (!in.enabled) {
      // Disabled: the streamed setpoint starts from where the axis is, at rest, when enabled.
      shaper_.initialise({in.position_m, 0.0, 0.0, 0.0});
      streaming_ = true;
    } else if (start || !streaming_) {
      // Bumpless start of the stream: at start-up from the measured position at rest, else
      // from the setpoint used at the last sample.
      shaper_.initialise(start ? ReferenceSample{in.position_m, 0.0, 0.0, 0.0} : last_setpoint_);
      streaming_ = true;
    } else {
      // A streamed position beyond the stroke cannot be reached: it is clamped to +-stroke_m
      // (1e308 would otherwise overflow the shaper's state to Inf).
      const double sp = std::fmin(std::fmax(in.setpoint_m, -axis_.stroke_m), axis_.stroke_m);
      const double n = std::round(interval_s / axis_.sample_time_s);  // whole periods (late samples)
      shaper_.advance(sp, n > 0.0 ? static_cast<int>(n < 11.0 ? n : 11.0) : 0);
    }
    const bool all_given = std::isfinite(in.setpoint_velocity_m_s) && std::isfinite(in.setpoint_acceleration_m_s2) &&
                           std::isfinite(in.setpoint_jerk_m_s3);
    ReferenceSample r = shaper_.sample();
    // The fit's (or the shaper's) setpoint is clamped too: the cubic through the last samples can
    // overshoot them at a reversal (+stroke, then -stroke: 1.14 x the stroke).
    r.r = std::fmin(std::fmax(all_given ? in.setpoint_m : r.r, -axis_.stroke_m), axis_.stroke_m);
    if (std::isfinite(in.setpoint_velocity_m_s)) r.rd = in.setpoint_velocity_m_s;
    if (std::isfinite(in.setpoint_acceleration_m_s2)) r.rdd = in.setpoint_acceleration_m_s2;
    if (std::isfinite(in.setpoint_jerk_m_s3)) r.rddd = in.setpoint_jerk_m_s3;
    if (!(std::isfinite(r.r) && std::isfinite(r.rd) && std::isfinite(r.rdd) && std::isfinite(r.rddd))) {
      // Never a non-finite setpoint: the last finite one, and the shaper restarts from it.
      r = last_setpoint_;
      shaper_.initialise(r);
    }
    last_setpoint_ = r;
    return Setpoint(nullptr, in.time_s, r);
  }

  double sample_time_s_;                ///< Ts: fixed for the controller's life (prepare_params reads it)
  AxisSettings axis_;
  SampleGuard guard_;
  Reference reference_;
  SetpointShaper shaper_;
  double bumpless_decay_;              ///< exp(-Ts / fault_decay_s) per sample
  ReferenceSample last_setpoint_{};    ///< the setpoint of the last good sample (finite)
  bool streaming_ = false;
  bool enabled_ = true;
  bool restart_law_ = false;           ///< the last command was not finite: initialise the law at the next good sample
  double bumpless_mA_ = 0.0;           ///< output minus law command, decaying after an enable
  // The pending slot of prepare_params (written only while handoff_ is free, read only while ready).
  HandoffFlag handoff_;
  AxisSettings pending_axis_{};
  Reference pending_reference_{};
  SetpointShaper pending_shaper_{};
  double pending_bumpless_decay_ = 0.0;
};

}  // namespace ehs::rt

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
// A law declares its hooks with EHS_RT_SAMPLED_LAW_HOOKS(Class) and checks its settings with
// checked(params) in its constructor.
// Real-time core: standard library only; step() never throws, never allocates.
#pragma once

#include <cmath>
#include <stdexcept>
#include <string>

#include "ehs/rt/axis_controller.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/rt/sample_guard.hpp"

namespace ehs::rt {

/// What a law's command() returns.
struct LawCommand {
  double current_mA = 0.0;  ///< unclipped command
  bool clipped = false;     ///< the law clipped it itself (its own limits): reported as Saturated
  double k_d = 0.0;         ///< the nonlinear gain used (proposed controller), else 0
};

/// The setpoint of the sample being processed: x1d and its derivatives at the sample's time
/// stamp, and the setpoint a short time ahead (for a law evaluated at a later instant).
class Setpoint {
 public:
  Setpoint(const Reference& ref, double t_s, const ReferenceSample& now) noexcept
      : ref_(&ref), t_s_(t_s), now_(now) {}
  [[nodiscard]] const ReferenceSample& now() const noexcept { return now_; }
  /// The setpoint h_s seconds after the sample (h_s = 0 gives now()).
  [[nodiscard]] ReferenceSample ahead(double h_s) const noexcept { return ref_->at(t_s_ + h_s); }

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
    const double u_applied = guard_.applied_current_mA();  // applied over the period that ended
    const Status s = guard_.check(in);
    double k_d = 0.0;
    Status status = s;
    if (is_error(s)) {
      if (!guard_.first_sample()) law.predict_only(u_applied);
      out.current_mA = guard_.safe_output();
    } else {
      if (guard_.first_sample() || guard_.needs_reinit()) {
        law.initialise(in);
      } else {
        law.observe(in, u_applied, guard_.last_interval_s());
      }
      const ReferenceSample ref = reference_.at(in.time_s);
      if (std::isfinite(ref.r)) last_reference_m_ = ref.r;
      const LawCommand c = law.command(in, Setpoint(reference_, in.time_s, ref), u_applied);
      double u = c.current_mA;
      Status sat = guard_.saturate(u);
      if (c.clipped && sat == Status::Ok) sat = Status::Saturated;
      guard_.accept(u);
      out.current_mA = u;
      k_d = std::isfinite(c.k_d) ? c.k_d : 0.0;
      status = combine_status(s, sat);
    }
    out.reference_m = last_reference_m_;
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
    last_reference_m_ = 0.0;
    static_cast<Law&>(*this).law_reset();
  }

  [[nodiscard]] double sample_time_s() const noexcept final { return axis_.sample_time_s; }
  [[nodiscard]] const AxisSettings& axis() const noexcept { return axis_; }
  [[nodiscard]] const SampleGuard& guard() const noexcept { return guard_; }

 protected:
  /// Assumes axis.validate() and reference.validate() are empty (the law's constructor checks).
  SampledController(const AxisSettings& axis, bool pressure_used, const ReferenceParams& reference) noexcept
      : axis_(axis), guard_(axis, pressure_used), reference_(reference) {}

 private:
  AxisSettings axis_;
  SampleGuard guard_;
  Reference reference_;
  double last_reference_m_ = 0.0;
};

}  // namespace ehs::rt

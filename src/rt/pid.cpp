#include "ehs/rt/pid.hpp"

#include <cmath>
#include <stdexcept>

namespace ehs::rt {

std::string PidParams::validate(std::string_view prefix) const {
  if (auto m = param::check(*this, prefix); !m.empty()) return m;
  auto finite = [](double v) { return std::isfinite(v); };
  if (!finite(sample_time_s) || !(sample_time_s > 0.0)) {
    return param::join(prefix, "sample_time_s") + ": must be finite and > 0 (got " + param::format_number(sample_time_s) + ")";
  }
  if (!finite(output_min) || !finite(output_max) || !(output_min < output_max)) {
    return param::join(prefix, "output_min") + ", output_max: must be finite with output_min < output_max (got " +
           param::format_number(output_min) + ", " + param::format_number(output_max) + ")";
  }
  return {};
}

DiscretePid::DiscretePid(const PidParams& p) : p_(p) {
  if (const auto m = p.validate(); !m.empty()) throw std::invalid_argument(m);
}

void DiscretePid::reset() noexcept {
  I_ = 0.0;
  D_ = 0.0;
  y_prev_ = 0.0;
  started_ = false;
}

PidTerms DiscretePid::update(double r, double rd, double y) noexcept {
  const double Ts = p_.sample_time_s, Tf = p_.derivative_filter_s;
  if (!started_) {
    y_prev_ = y;
    started_ = true;
  }
  PidTerms t;
  const double e = r - y;
  D_ = Tf / (Tf + Ts) * D_ - p_.kd / (Tf + Ts) * (y - y_prev_);
  y_prev_ = y;
  t.p = p_.kp * e;
  t.i = I_;
  t.d = D_;
  t.ff = p_.velocity_feedforward * rd;
  t.v = t.p + t.i + t.d + t.ff;
  t.u = t.v < p_.output_min ? p_.output_min : (t.v > p_.output_max ? p_.output_max : t.v);
  t.clipped = t.u != t.v;
  switch (p_.anti_windup) {
    case AntiWindup::None:
      I_ += p_.ki * Ts * e;
      break;
    case AntiWindup::BackCalculation:
      I_ += p_.ki * Ts * e + Ts / p_.tracking_time_s * (t.u - t.v);
      break;
    case AntiWindup::ConditionalIntegration: {
      const bool winding = t.clipped && ((t.v > p_.output_max && e > 0.0) || (t.v < p_.output_min && e < 0.0));
      if (!winding) I_ += p_.ki * Ts * e;
      break;
    }
  }
  return t;
}

std::string PidControllerParams::validate() const {
  if (auto m = pid.validate("pid."); !m.empty()) return m;
  if (auto m = reference.validate("reference."); !m.empty()) return m;
  SampleGuardParams g = guard;
  g.sample_time_s = pid.sample_time_s;
  if (auto m = g.validate(); !m.empty()) return "guard." + m;
  return {};
}

namespace {
PidControllerParams normalised(PidControllerParams p) {
  if (const auto m = p.validate(); !m.empty()) throw std::invalid_argument(m);
  p.guard.sample_time_s = p.pid.sample_time_s;
  p.guard.pressure_used = false;
  // The PID's own limits never exceed the rated current, so that its anti-windup sees the limit
  // that is actually applied.
  const double rated = p.guard.rated_current_mA;
  if (p.pid.output_max > rated) p.pid.output_max = rated;
  if (p.pid.output_min < -rated) p.pid.output_min = -rated;
  if (!(p.pid.output_min < p.pid.output_max))
    throw std::invalid_argument("pid.output_min/output_max: no room inside +-guard.rated_current_mA");
  return p;
}
}  // namespace

PidController::PidController(const PidControllerParams& params)
    : p_(normalised(params)), pid_(p_.pid), reference_(p_.reference), guard_(p_.guard) {}

void PidController::reset() noexcept {
  pid_.reset();
  guard_.reset();
}

Status PidController::step(const AxisInput& in, AxisOutput& out) noexcept {
  const Status s = guard_.check(in);
  const ReferenceSample ref = reference_.at(std::isfinite(in.time_s) ? in.time_s : guard_.last_time_s());
  out.reference_m = ref.r;
  out.k_d = 0.0;
  out.z_hat[1] = out.z_hat[2] = out.z_hat[3] = 0.0;
  if (is_error(s)) {
    out.current_mA = guard_.safe_output();
    out.z_hat[0] = 0.0;
    out.status = s;
    return s;
  }
  if (guard_.needs_reinit()) pid_.reset();  // a long fault: start over as at start-up
  out.z_hat[0] = in.position_m;
  const PidTerms t = pid_.update(ref.r, ref.rd, in.position_m);
  double u = t.u;
  Status sat = guard_.saturate(u);
  if (t.clipped && sat == Status::Ok) sat = Status::Saturated;  // clipped by the PID's own limits
  guard_.accept(u);
  out.current_mA = u;
  out.status = s == Status::Recovered ? s : sat;
  return out.status;
}

}  // namespace ehs::rt

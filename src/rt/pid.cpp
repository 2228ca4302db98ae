// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/pid.hpp"

#include <cmath>
#include <stdexcept>

namespace ehs::rt {

std::string PidParams::validate(std::string_view prefix) const {
  return param::check(*this, prefix);
}

DiscretePid::DiscretePid(const PidParams& p, double sample_time_s, double output_limit_mA)
    : p_(p), Ts_(sample_time_s), limit_mA_(output_limit_mA) {
  if (const auto m = p.validate(); !m.empty()) throw std::invalid_argument(m);
  if (!(std::isfinite(Ts_) && Ts_ > 0.0)) throw std::invalid_argument("axis.sample_time_s: must be finite and > 0");
  if (!(std::isfinite(limit_mA_) && limit_mA_ > 0.0))
    throw std::invalid_argument("axis.rated_current_mA: must be finite and > 0");
}

void DiscretePid::reset() noexcept {
  I_ = 0.0;
  D_ = 0.0;
  y_prev_ = 0.0;
  started_ = false;
}

PidTerms DiscretePid::update(double r, double rd, double y) noexcept {
  const double Ts = Ts_, Tf = p_.derivative_filter_s;
  const double u_min = -limit_mA_, u_max = limit_mA_;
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
  t.u = t.v < u_min ? u_min : (t.v > u_max ? u_max : t.v);
  t.clipped = t.u != t.v;
  switch (p_.anti_windup) {
    case AntiWindup::None:
      I_ += p_.ki * Ts * e;
      break;
    case AntiWindup::BackCalculation:
      I_ += p_.ki * Ts * e + Ts / p_.tracking_time_s * (t.u - t.v);
      break;
    case AntiWindup::ConditionalIntegration: {
      const bool winding = t.clipped && ((t.v > u_max && e > 0.0) || (t.v < u_min && e < 0.0));
      if (!winding) I_ += p_.ki * Ts * e;
      break;
    }
  }
  return t;
}

std::string PidControllerParams::validate() const {
  if (auto m = axis.validate("axis."); !m.empty()) return m;
  if (auto m = pid.validate("pid."); !m.empty()) return m;
  if (auto m = reference.validate("reference."); !m.empty()) return m;
  return {};
}

namespace {
constexpr DiagnosticInfo kDiagnostics[] = {
    {"y", "m", "measured position the PID used (0 on a rejected sample)"},
};
}  // namespace

PidController::PidController(const PidControllerParams& params)
    : SampledController(checked(params).axis, false, params.reference),
      p_(params),
      pid_(p_.pid, p_.axis.sample_time_s, p_.axis.rated_current_mA) {}

std::string PidController::law_prepare(const PidControllerParams& p) {
  prepared_ = p;
  return {};
}

void PidController::law_adopt() noexcept {
  p_ = prepared_;
  pid_.set_params(p_.pid, p_.axis.rated_current_mA);  // I, D and y_{k-1} are kept
}

std::span<const DiagnosticInfo> PidController::diagnostics() const noexcept { return kDiagnostics; }

void PidController::law_reset() noexcept {
  pid_.reset();
  y_ = 0.0;
}

void PidController::initialise(const AxisInput&) noexcept { pid_.reset(); }  // start over as at start-up

void PidController::observe(const AxisInput&, double, double) noexcept {}

void PidController::predict_only(double) noexcept { y_ = 0.0; }

LawCommand PidController::command(const AxisInput& in, const Setpoint& sp, double) noexcept {
  y_ = in.position_m;
  const PidTerms t = pid_.update(sp.now().r, sp.now().rd, in.position_m);
  return {t.u, t.clipped, 0.0};
}

void PidController::write_diagnostics(double* d) const noexcept { d[0] = y_; }

}  // namespace ehs::rt

#include "ehs/rt/reference.hpp"

#include <cmath>
#include <numbers>

namespace ehs::rt {

std::string ReferenceParams::validate() const {
  auto finite = [](double v) { return std::isfinite(v); };
  if (!finite(amplitude_m)) return "reference.amplitude_m: must be finite";
  if (!finite(offset_m)) return "reference.offset_m: must be finite";
  if (!finite(phase_rad)) return "reference.phase_rad: must be finite";
  // Every field is checked whatever the kind: a NaN is never a sensible setting.
  if (!finite(frequency_Hz) || frequency_Hz < 0.0) return "reference.frequency_Hz: must be finite and >= 0";
  if (!finite(step_time_s) || step_time_s < 0.0) return "reference.step_time_s: must be finite and >= 0";
  if (!finite(shaper_bandwidth_rad_s) || shaper_bandwidth_rad_s <= 0.0) {
    return "reference.shaper_bandwidth_rad_s: must be finite and > 0";
  }
  if (!finite(filter_bandwidth_rad_s) || filter_bandwidth_rad_s <= 0.0) {
    return "reference.filter_bandwidth_rad_s: must be finite and > 0";
  }
  return {};
}

ReferenceSample Reference::at(double t) const noexcept {
  ReferenceSample s;
  if (p_.kind == ReferenceKind::Sine) {
    const double w = 2.0 * std::numbers::pi * p_.frequency_Hz;
    const double th = w * t + p_.phase_rad;
    const double A = p_.amplitude_m;
    const double sn = std::sin(th), cs = std::cos(th);
    s.r = p_.offset_m + A * sn;
    s.rd = A * w * cs;
    s.rdd = -A * w * w * sn;
    s.rddd = -A * w * w * w * cs;
    return s;
  }
  // SmoothedStep: closed-form response of w^4/(s+w)^4 (header comment).
  s.r = p_.offset_m;
  if (t <= p_.step_time_s) return s;
  const double w = p_.filter_bandwidth_rad_s;
  const double tau = w * (t - p_.step_time_s);
  const double e = std::exp(-tau);
  const double A = p_.amplitude_m;
  const double t2 = tau * tau, t3 = t2 * tau;
  s.r = p_.offset_m + A * (1.0 - e * (1.0 + tau + 0.5 * t2 + t3 / 6.0));
  s.rd = A * w * e * (t3 / 6.0);
  s.rdd = A * w * w * e * (0.5 * t2 - t3 / 6.0);
  s.rddd = A * w * w * w * e * (tau - t2 + t3 / 6.0);
  return s;
}

}  // namespace ehs::rt

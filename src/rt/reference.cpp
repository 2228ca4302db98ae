// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/reference.hpp"

#include <cmath>
#include <numbers>

namespace ehs::rt {

ReferenceSample Reference::plain_at(double t) const noexcept {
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

ReferenceSample Reference::at(double t) const noexcept {
  ReferenceSample g = plain_at(t);
  const double T = p_.smooth_start_s;
  if (!(T > 0.0) || t >= T) return g;
  // The smooth start of the header comment: r = offset + s(t/T) (g - offset).
  const double x = t <= 0.0 ? 0.0 : t / T;
  const double x2 = x * x, x3 = x2 * x, x4 = x3 * x;
  const double s0 = x4 * (35.0 + x * (-84.0 + x * (70.0 - 20.0 * x)));
  const double s1 = x3 * (140.0 + x * (-420.0 + x * (420.0 - 140.0 * x))) / T;
  const double s2 = x2 * (420.0 + x * (-1680.0 + x * (2100.0 - 840.0 * x))) / (T * T);
  const double s3 = x * (840.0 + x * (-5040.0 + x * (8400.0 - 4200.0 * x))) / (T * T * T);
  const double g0 = g.r - p_.offset_m;
  ReferenceSample r;
  r.r = p_.offset_m + s0 * g0;
  r.rd = s1 * g0 + s0 * g.rd;
  r.rdd = s2 * g0 + 2.0 * s1 * g.rd + s0 * g.rdd;
  r.rddd = s3 * g0 + 3.0 * s2 * g.rd + 3.0 * s1 * g.rdd + s0 * g.rddd;
  return r;
}

}  // namespace ehs::rt

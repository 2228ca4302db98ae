// SPDX-License-Identifier: BSD-3-Clause
// Reference generators for (55): the desired position x1d and its first three derivatives.
//
// (55) differentiates the reference three times (z3d contains d(z2d)/dt, and u contains
// d(z3d)/dt), so a step must be smoothed (docs/paper-deviations.md item 7). SmoothedStep is the step response of
// the 4th-order critically damped prefilter w^4/(s + w)^4, in closed form:
//   r(t) = r0 + A (1 - e^{-wt} (1 + wt + (wt)^2/2 + (wt)^3/6)),   A = r1 - r0, t >= t0
// whose derivatives are A w^k f_k(wt) e^{-wt} with
//   f_1 = tau^3/6,  f_2 = tau^2/2 - tau^3/6,  f_3 = tau - tau^2 + tau^3/6.
//
// Smooth start (smooth_start_s = T > 0; docs/paper-deviations.md item 14): over [0, T] the
// reference's deviation from offset_m is multiplied by the C3 smoothstep
//   s(x) = 35 x^4 - 84 x^5 + 70 x^6 - 20 x^7,   x = t / T,
// whose first three derivatives vanish at both ends, so x1d starts at (offset, 0, 0, 0) - at rest,
// as the plant - and equals the plain reference from T on. With g = r - offset (the plain one):
//   r = offset + s g,  r' = s' g + s g',  r'' = s'' g + 2 s' g' + s g'',
//   r''' = s''' g + 3 s'' g' + 3 s' g'' + s g'''   (s^(k) in time: d^k s/dx^k / T^k).
// Real-time core: standard library only, no allocation, no exceptions.
#pragma once

#include <limits>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

namespace ehs::rt {

/// The reference and its first three time derivatives at one instant.
struct ReferenceSample {
  double r = 0.0;     ///< x1d [m]
  double rd = 0.0;    ///< dx1d/dt [m/s]
  double rdd = 0.0;   ///< d2x1d/dt2 [m/s^2]
  double rddd = 0.0;  ///< d3x1d/dt3 [m/s^3]
};

enum class ReferenceKind { Sine, SmoothedStep };

/// Plain, validated description of a reference. Sine: offset + amplitude sin(2 pi f t + phase).
/// SmoothedStep: from `offset_m` to `offset_m + amplitude_m` at `step_time_s`, prefilter
/// bandwidth `filter_bandwidth_rad_s`.
struct ReferenceParams {
  ReferenceKind kind = ReferenceKind::Sine;
  double amplitude_m = 0.02;
  double frequency_Hz = 0.5;
  double phase_rad = 0.0;
  double offset_m = 0.0;
  double step_time_s = 0.0;
  double filter_bandwidth_rad_s = 30.0;
  /// How the derivatives of a streamed position setpoint are made (setpoint_shaper.hpp): inf (the
  /// default) = the cubic fit over the last 8 samples (no lag on a smooth stream); finite = the
  /// bandwidth w of the shaper w^4/(s + w)^4 (ramp lag 4/w), for a stepwise or noisy stream.
  double shaper_bandwidth_rad_s = std::numeric_limits<double>::infinity();
  /// Smooth start over [0, smooth_start_s] (header comment); 0 = off (the plain reference).
  double smooth_start_s = 0.0;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.choice(self.kind, {"type", "-", "desired position x1d(t)"},
             Choices<ReferenceKind>{{{"sine", ReferenceKind::Sine}, {"step", ReferenceKind::SmoothedStep}}});
    v.number(self.amplitude_m, {"amplitude_m", "m", "sine amplitude, or step height"}, finite());
    v.number(self.frequency_Hz, {"frequency_Hz", "Hz", "sine frequency (0.02 sin(pi t): 0.5 Hz)"}, non_negative());
    v.number(self.phase_rad, {"phase_rad", "rad", "sine phase"}, finite());
    v.number(self.offset_m, {"offset_m", "m", "sine offset, or step start value"}, finite());
    v.number(self.step_time_s, {"step_time_s", "s", "time of the step"}, non_negative());
    v.number(self.filter_bandwidth_rad_s, {"filter_bandwidth_rad_s", "rad/s",
                                      "bandwidth of the 4th-order critically damped step prefilter"}, positive());
    v.number(self.shaper_bandwidth_rad_s, {"shaper_bandwidth_rad_s", "rad/s",
                                      "derivatives of a streamed position setpoint: inf = a cubic fit over the last 8 "
                                      "samples (no lag on a smooth stream); finite = the bandwidth w of the shaper "
                                      "w^4/(s+w)^4 (ramp lag 4/w; for a stepwise or noisy stream)"},
             param::Range{0.0, std::numeric_limits<double>::infinity(), false, true, true,
                          "inf = the cubic fit, docs/realtime-core.md"});
    v.number(self.smooth_start_s, {"smooth_start_s", "s",
                              "smooth start: x1d - offset is faded in over [0, smooth_start_s] by a C3 smoothstep, "
                              "so x1d starts at rest (0 = off)"},
             non_negative());
  }
  /// Every field is checked whatever the kind: a NaN is never a sensible setting.
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

/// Stateless evaluation: the same time gives the same sample, so it can be called from an ODE
/// right-hand side as well as from a sampled loop.
class Reference {
 public:
  Reference() = default;
  /// Assumes params.validate() is empty (use make_reference() at setup to check).
  explicit Reference(const ReferenceParams& params) noexcept : p_(params) {}
  [[nodiscard]] ReferenceSample at(double t_s) const noexcept;
  /// The reference without the smooth start.
  [[nodiscard]] ReferenceSample plain_at(double t_s) const noexcept;
  [[nodiscard]] const ReferenceParams& params() const noexcept { return p_; }

 private:
  ReferenceParams p_{};
};

}  // namespace ehs::rt

// SPDX-License-Identifier: BSD-3-Clause
// Setpoint shaper: from a streamed position setpoint alone, the derivatives that (55) needs.
// The filter is the 4th-order critically damped prefilter of the built-in smoothed step
// (reference.hpp), w^4 / (s + w)^4, as a state-space chain whose state is the shaped setpoint and
// its first three derivatives x = (r, r', r'', r'''):
//   x' = A x + B u,  A = [[0,1,0,0],[0,0,1,0],[0,0,0,1],[-w^4,-4w^3,-6w^2,-4w]],  B = (0,0,0,w^4)
// driven by the streamed position u held over the period (zero-order hold), and discretised
// exactly at Ts (Phi = expm(A Ts), Gamma = int_0^Ts expm(A s) ds B, one augmented 5x5 exponential
// at setup). Its derivatives are exact derivatives of its output, so (55)'s virtual controls see a
// consistent, three times differentiable setpoint. The steady-state lag of a ramp is 4/w.
// A late sample propagates over the actual interval in whole periods (Phi applied n times).
//
// Bandwidth inf selects the other way (no shaper): the setpoint and its derivatives are those of
// the least-squares cubic through the last kFitSamples streamed positions, evaluated at the
// newest one (fixed weights from Ts, computed at setup). A stream that is a cubic in time over the
// window (a jerk-limited S-curve between its switching instants) comes out exactly, with no lag;
// near a switch the estimate is spread over the window (kFitSamples - 1 = 7 periods). For a
// smooth stream without noise; the shaper is the choice for a stepwise or noisy one. A late
// sample fills the missed periods by linear interpolation.
//
// The fit's start (bandwidth inf): whenever the path starts from a given sample s (initialise():
// the first sample from the measured position at rest, an enable, a restart after a long fault,
// a change from the shaper to the fit at run time, a non-finite setpoint's fallback), the stream
// may be far from s (enabling mid-move: the held position 4 mm behind the stream). The
// fit alone would close that gap as a step spread over its window. Instead the setpoint moves
// from s to the stream in three phases:
//   1. Shaping: the shaper w_t^4/(s + w_t)^4 at w_t = kTransitionBandwidth_rad_s runs from s with
//      the stream as input, while the window fills with kFitSamples streamed positions.
//   2. Blending: with a full window, the setpoint is the fit f plus an offset e = x - f taken at
//      that sample (so r and its three derivatives are continuous), and e decays as the free
//      response of the same filter, e <- Phi e (critically damped, smooth; the stream's motion
//      itself is carried by the fit, without the shaper's lag 4/w_t).
//   3. Fit: once |e_i| <= kHandoverTolerance_m w_t^i for every i, e is dropped (a change of at
//      most that much) and the fit alone gives the setpoint, with its <= 2-sample lag.
// A stream at rest where s is (the S-curve, from the axis at rest there) hands over at the full
// window with e ~ 0: the fit alone's result. A moving one hands over once e has decayed.
// Setup uses Eigen (in the .cpp); stepping is plain arrays: no allocation, no exceptions.
#pragma once

#include <array>
#include <cstddef>
#include <string>

#include "ehs/rt/reference.hpp"

namespace ehs::rt {

class SetpointShaper {
 public:
  static constexpr std::size_t kFitSamples = 8;  ///< window of the cubic fit (bandwidth inf)
  /// The fit's start: the bandwidth of the transition from the start sample to the stream.
  static constexpr double kTransitionBandwidth_rad_s = 100.0;
  /// The fit's start: the offset left when the fit takes over (position; derivative i: x w_t^i).
  static constexpr double kHandoverTolerance_m = 1e-9;
  /// Where the fit's start is (header comment); the shaper (finite bandwidth) is always Fit.
  enum class Phase { Shaping, Blending, Fit };

  SetpointShaper() = default;
  /// Throws std::invalid_argument unless Ts is finite and > 0 and the bandwidth > 0 (inf = the
  /// cubic fit instead of the filter).
  SetpointShaper(double bandwidth_rad_s, double sample_time_s);

  /// Starts at the given setpoint sample (r and its derivatives), e.g. (y, 0, 0, 0).
  void initialise(const ReferenceSample& s) noexcept;
  /// Advances `periods` whole periods (>= 1) with the streamed position u held.
  void advance(double u_m, int periods = 1) noexcept;
  /// The discretisation of `o` (its bandwidth), keeping this shaper's state (run-time change).
  void adopt_design(const SetpointShaper& o) noexcept {
    const ReferenceSample now = sample();
    Phi_ = o.Phi_;
    Gamma_ = o.Gamma_;
    W_ = o.W_;
    Ts_ = o.Ts_;
    wt_ = o.wt_;
    if (fit_ != o.fit_) {
      fit_ = o.fit_;
      initialise(now);
    }
  }
  [[nodiscard]] ReferenceSample sample() const noexcept;
  [[nodiscard]] bool fit() const noexcept { return fit_; }
  /// The fit's phase (header comment); Phase::Fit for the shaper.
  [[nodiscard]] Phase phase() const noexcept { return phase_; }

 private:
  std::array<double, 16> Phi_{};
  std::array<double, 4> Gamma_{};
  std::array<double, 4> x_{};  ///< the shaper's state; the fit's start: shaped (1.) or offset e (2.)
  // The cubic fit: weights (row d gives derivative d at the newest sample) over the window y_,
  // y_[0] the oldest.
  bool fit_ = false;
  double Ts_ = 0.0;
  double wt_ = 0.0;  ///< the fit's transition bandwidth (kTransitionBandwidth_rad_s); 0 for the shaper
  std::array<double, 4 * kFitSamples> W_{};
  std::array<double, kFitSamples> y_{};
  Phase phase_ = Phase::Fit;
  std::size_t streamed_ = 0;  ///< streamed positions in the window since initialise() (to kFitSamples)
  [[nodiscard]] ReferenceSample fit_sample() const noexcept;
  /// One period of the discretised filter with u held.
  [[nodiscard]] std::array<double, 4> step(const std::array<double, 4>& x, double u) const noexcept;
};

}  // namespace ehs::rt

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
    if (fit_ != o.fit_) {
      fit_ = o.fit_;
      initialise(now);
    }
  }
  [[nodiscard]] ReferenceSample sample() const noexcept;
  [[nodiscard]] bool fit() const noexcept { return fit_; }

 private:
  std::array<double, 16> Phi_{};
  std::array<double, 4> Gamma_{};
  std::array<double, 4> x_{};
  // The cubic fit: weights (row d gives derivative d at the newest sample) over the window y_,
  // y_[0] the oldest.
  bool fit_ = false;
  double Ts_ = 0.0;
  std::array<double, 4 * kFitSamples> W_{};
  std::array<double, kFitSamples> y_{};
};

}  // namespace ehs::rt

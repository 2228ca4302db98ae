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
// Setup uses Eigen (in the .cpp); stepping is plain arrays: no allocation, no exceptions.
#pragma once

#include <array>
#include <string>

#include "ehs/rt/reference.hpp"

namespace ehs::rt {

class SetpointShaper {
 public:
  SetpointShaper() = default;
  /// Throws std::invalid_argument unless bandwidth and Ts are finite and > 0.
  SetpointShaper(double bandwidth_rad_s, double sample_time_s);

  /// Starts at the given setpoint sample (r and its derivatives), e.g. (y, 0, 0, 0).
  void initialise(const ReferenceSample& s) noexcept { x_ = {s.r, s.rd, s.rdd, s.rddd}; }
  /// Advances `periods` whole periods (>= 1) with the streamed position u held.
  void advance(double u_m, int periods = 1) noexcept;
  /// The discretisation of `o` (its bandwidth), keeping this shaper's state (run-time change).
  void adopt_design(const SetpointShaper& o) noexcept {
    Phi_ = o.Phi_;
    Gamma_ = o.Gamma_;
  }
  [[nodiscard]] ReferenceSample sample() const noexcept { return {x_[0], x_[1], x_[2], x_[3]}; }

 private:
  std::array<double, 16> Phi_{};
  std::array<double, 4> Gamma_{};
  std::array<double, 4> x_{};
};

}  // namespace ehs::rt

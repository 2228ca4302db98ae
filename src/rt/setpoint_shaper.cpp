// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/setpoint_shaper.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace ehs::rt {

SetpointShaper::SetpointShaper(double w, double Ts) {
  if (!(w > 0.0)) throw std::invalid_argument("reference.shaper_bandwidth_rad_s: must be > 0 (inf = the cubic fit)");
  if (!(std::isfinite(Ts) && Ts > 0.0)) throw std::invalid_argument("axis.sample_time_s: must be finite and > 0");
  Ts_ = Ts;
  if (std::isinf(w)) {
    // Least squares in tau = t / Ts (sample i at tau = i - (N - 1)): c = pinv(V) y with V's
    // columns 1, tau, tau^2/2, tau^3/6; derivative d of the time signal is c_d / Ts^d.
    fit_ = true;
    constexpr int N = static_cast<int>(kFitSamples);
    Eigen::Matrix<double, N, 4> V;
    for (int i = 0; i < N; ++i) {
      const double tau = i - (N - 1);
      V(i, 0) = 1.0;
      V(i, 1) = tau;
      V(i, 2) = tau * tau / 2.0;
      V(i, 3) = tau * tau * tau / 6.0;
    }
    const Eigen::Matrix<double, 4, N> P = (V.transpose() * V).ldlt().solve(V.transpose());
    for (int d = 0; d < 4; ++d) {
      for (int i = 0; i < N; ++i) W_[static_cast<std::size_t>(d * N + i)] = P(d, i) / std::pow(Ts, d);
    }
    // The fit's start runs the shaper at the transition bandwidth (header comment).
    w = wt_ = kTransitionBandwidth_rad_s;
  }
  // Time-scaled coordinates tau = w t, x~_i = x_i / w^i: A~ has the coefficients of (s + 1)^4.
  Eigen::Matrix<double, 5, 5> M = Eigen::Matrix<double, 5, 5>::Zero();
  M(0, 1) = M(1, 2) = M(2, 3) = 1.0;
  M(3, 0) = -1.0;
  M(3, 1) = -4.0;
  M(3, 2) = -6.0;
  M(3, 3) = -4.0;
  M(3, 4) = 1.0;
  const Eigen::Matrix<double, 5, 5> E = (M * (w * Ts)).exp();
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) Phi_[static_cast<std::size_t>(4 * i + j)] = E(i, j) * std::pow(w, i - j);
    Gamma_[static_cast<std::size_t>(i)] = E(i, 4) * std::pow(w, i);
  }
}

void SetpointShaper::initialise(const ReferenceSample& s) noexcept {
  x_ = {s.r, s.rd, s.rdd, s.rddd};
  if (!fit_) {
    phase_ = Phase::Fit;
    return;
  }
  // The window as if the stream had followed s's polynomial (until it holds kFitSamples streamed
  // positions it is not used); the transition starts at s.
  for (std::size_t i = 0; i < kFitSamples; ++i) {
    const double t = (static_cast<double>(i) - static_cast<double>(kFitSamples - 1)) * Ts_;
    y_[i] = s.r + t * (s.rd + t * (s.rdd / 2.0 + t * s.rddd / 6.0));
  }
  phase_ = Phase::Shaping;
  streamed_ = 0;
}

ReferenceSample SetpointShaper::fit_sample() const noexcept {
  std::array<double, 4> c{};
  for (std::size_t d = 0; d < 4; ++d) {
    for (std::size_t i = 0; i < kFitSamples; ++i) c[d] += W_[d * kFitSamples + i] * y_[i];
  }
  return {c[0], c[1], c[2], c[3]};
}

ReferenceSample SetpointShaper::sample() const noexcept {
  if (!fit_ || phase_ == Phase::Shaping) return {x_[0], x_[1], x_[2], x_[3]};
  ReferenceSample f = fit_sample();
  if (phase_ == Phase::Blending) {
    f.r += x_[0];
    f.rd += x_[1];
    f.rdd += x_[2];
    f.rddd += x_[3];
  }
  return f;
}

void SetpointShaper::advance(double u, int periods) noexcept {
  if (periods <= 0) return;
  if (fit_) {
    const double last = y_[kFitSamples - 1];
    for (int k = 1; k <= periods; ++k) {  // missed periods: linear between the last and u
      for (std::size_t i = 0; i + 1 < kFitSamples; ++i) y_[i] = y_[i + 1];
      y_[kFitSamples - 1] = last + (u - last) * static_cast<double>(k) / static_cast<double>(periods);
    }
    if (phase_ == Phase::Fit) return;
    const std::size_t p = static_cast<std::size_t>(periods);
    streamed_ = streamed_ + p < kFitSamples ? streamed_ + p : kFitSamples;
    if (phase_ == Phase::Shaping) {
      // 1. The shaper, with the stream as input, over the periods; 2. from a full window on.
      for (int k = 0; k < periods; ++k) x_ = step(x_, u);
      if (streamed_ < kFitSamples) return;
      const ReferenceSample f = fit_sample();
      x_ = {x_[0] - f.r, x_[1] - f.rd, x_[2] - f.rdd, x_[3] - f.rddd};
      phase_ = Phase::Blending;
    } else {
      for (int k = 0; k < periods; ++k) x_ = step(x_, 0.0);  // the offset's free response
    }
    // 3. The fit alone once the offset is below the tolerance (scaled by w_t per derivative).
    double tol = kHandoverTolerance_m;
    for (std::size_t i = 0; i < 4; ++i, tol *= wt_) {
      if (!(std::fabs(x_[i]) <= tol)) return;
    }
    x_ = {};
    phase_ = Phase::Fit;
    return;
  }
  for (int k = 0; k < periods; ++k) x_ = step(x_, u);
}

std::array<double, 4> SetpointShaper::step(const std::array<double, 4>& x, double u) const noexcept {
  std::array<double, 4> n{};
  for (std::size_t i = 0; i < 4; ++i) {
    const double* row = &Phi_[4 * i];
    n[i] = row[0] * x[0] + row[1] * x[1] + row[2] * x[2] + row[3] * x[3] + Gamma_[i] * u;
  }
  return n;
}

}  // namespace ehs::rt

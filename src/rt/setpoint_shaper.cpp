// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/setpoint_shaper.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <unsupported/Eigen/MatrixFunctions>

namespace ehs::rt {

SetpointShaper::SetpointShaper(double w, double Ts) {
  if (!(std::isfinite(w) && w > 0.0)) throw std::invalid_argument("reference.shaper_bandwidth_rad_s: must be finite and > 0");
  if (!(std::isfinite(Ts) && Ts > 0.0)) throw std::invalid_argument("axis.sample_time_s: must be finite and > 0");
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

void SetpointShaper::advance(double u, int periods) noexcept {
  for (int k = 0; k < periods; ++k) {
    std::array<double, 4> n{};
    for (std::size_t i = 0; i < 4; ++i) {
      const double* row = &Phi_[4 * i];
      n[i] = row[0] * x_[0] + row[1] * x_[1] + row[2] * x_[2] + row[3] * x_[3] + Gamma_[i] * u;
    }
    x_ = n;
  }
}

}  // namespace ehs::rt

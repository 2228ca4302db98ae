// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/discrete_hgeso.hpp"

#include <Eigen/Dense>
#include <unsupported/Eigen/MatrixFunctions>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ehs::rt {

namespace {

using Mat4 = Eigen::Matrix4d;

/// Given gains must keep every eigenvalue this far inside the unit circle: a magnitude that is 1
/// up to rounding (e.g. the z4 integrator left uncorrected) is not stable.
constexpr double kUnitCircleMargin = 1e-9;

Mat4 to_eigen(const std::array<double, 16>& a) {
  Mat4 M;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) M(i, j) = a[static_cast<std::size_t>(4 * i + j)];
  return M;
}

/// The linear part A of (38) without injection (header comment).
Mat4 observer_A(const model::Coefficients& c) {
  Mat4 A = Mat4::Zero();
  A(0, 1) = 1.0;
  A(1, 2) = 1.0;
  A(2, 0) = -c.a1 * c.h3;
  A(2, 1) = -(c.a1 + c.a2 * c.h3 + c.a3 * c.h2);
  A(2, 2) = -(c.a2 + c.h3);
  A(2, 3) = 1.0;
  return A;
}

/// Time-scaling T = diag(1, 1/Ts, 1/Ts^2, 1/Ts^3): z = T zs makes Phi_s = T^-1 Phi T of order 1.
Eigen::Vector4d time_scale(double Ts) { return {1.0, 1.0 / Ts, 1.0 / (Ts * Ts), 1.0 / (Ts * Ts * Ts)}; }

}  // namespace

bool DiscreteHgesoParams::gains_given() const noexcept {
  for (double g : gains)
    if (!std::isfinite(g)) return false;
  return true;
}

DiscreteObserverModel discretise_observer(const model::Coefficients& c, double Ts) {
  // Scale time (tau = t / Ts) and states (time_scale) so that the exponential is well balanced:
  // expm([[A, e3], [0, 0]] Ts) = [[Phi, Gamma], [0, 1]].
  const Eigen::Vector4d s = time_scale(Ts);
  const Mat4 A = observer_A(c);
  Eigen::Matrix<double, 5, 5> M = Eigen::Matrix<double, 5, 5>::Zero();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) M(i, j) = A(i, j) * Ts * s(j) / s(i);  // T^-1 A T Ts
  M(2, 4) = Ts / s(2);                                                   // T^-1 e3 Ts
  const Eigen::Matrix<double, 5, 5> E = M.exp();
  DiscreteObserverModel m;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) m.Phi[static_cast<std::size_t>(4 * i + j)] = E(i, j) * s(i) / s(j);
    m.Gamma[static_cast<std::size_t>(i)] = E(i, 4) * s(i);
  }
  return m;
}

std::array<double, 4> place_current_estimator(const DiscreteObserverModel& m,
                                              const std::array<double, 4>& poles, double Ts) {
  const Eigen::Vector4d s = time_scale(Ts);
  const Mat4 Phi = to_eigen(m.Phi);
  Mat4 F;  // Phi_s = T^-1 Phi T
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) F(i, j) = Phi(i, j) * s(j) / s(i);
  // Error dynamics F - K (C F): observer pole placement for the pair (F, H = C F), C T = C.
  const Eigen::RowVector4d H = F.row(0);
  Mat4 O;
  O.row(0) = H;
  for (int i = 1; i < 4; ++i) O.row(i) = O.row(i - 1) * F;
  Mat4 pF = Mat4::Identity();
  for (double p : poles) pF = pF * (F - p * Mat4::Identity());
  const Eigen::Vector4d K = pF * O.fullPivLu().solve(Eigen::Vector4d(0.0, 0.0, 0.0, 1.0));
  std::array<double, 4> Lc{};
  for (int i = 0; i < 4; ++i) Lc[static_cast<std::size_t>(i)] = K(i) * s(i);  // Lc = T K
  return Lc;
}

std::array<double, 16> error_dynamics(const DiscreteObserverModel& m,
                                      const std::array<double, 4>& Lc) noexcept {
  std::array<double, 16> E{};
  for (std::size_t i = 0; i < 4; ++i)
    for (std::size_t j = 0; j < 4; ++j) E[4 * i + j] = m.Phi[4 * i + j] - Lc[i] * m.Phi[j];
  return E;
}

std::string DiscreteHgesoParams::validate(const model::Coefficients& c, double sample_time_s) const {
  if (!std::isfinite(sample_time_s) || sample_time_s <= 0.0) {
    return "axis.sample_time_s: must be finite and > 0";
  }
  {
    // The exact discretisation must be finite (it is not for absurd but individually valid
    // plant settings, or a sample time far beyond the plant's time scales).
    const DiscreteObserverModel m = discretise_observer(c, sample_time_s);
    bool finite = true;
    for (double v : m.Phi) finite = finite && std::isfinite(v);
    for (double v : m.Gamma) finite = finite && std::isfinite(v);
    if (!finite) {
      char buf[300];
      std::snprintf(buf, sizeof buf,
                    "axis.sample_time_s: the observer's exact discretisation at Ts = %g s is not finite "
                    "(hydraulic natural frequency %g rad/s); choose a plausible plant and sample time",
                    sample_time_s, model::hydraulic_natural_frequency_rad_s(c));
      return buf;
    }
  }
  int n_finite = 0;
  for (std::size_t i = 0; i < gains.size(); ++i) {
    if (std::isinf(gains[i])) {  // NaN = designed; an infinite gain is neither a gain nor "designed"
      char buf[200];
      std::snprintf(buf, sizeof buf, "observer.gains: Lc%zu = %s: must be finite (or all four NaN = designed from "
                    "observer.bandwidth_rad_s)", i + 1, gains[i] > 0 ? "inf" : "-inf");
      return buf;
    }
    n_finite += std::isfinite(gains[i]) ? 1 : 0;
  }
  if (n_finite != 0 && n_finite != 4) {
    return "observer.gains: give all four current-estimator gains Lc1..Lc4 (finite) or none";
  }
  if (n_finite == 0) {
    if (!std::isfinite(bandwidth_rad_s) || bandwidth_rad_s <= 0.0) {
      return "observer.bandwidth_rad_s: must be finite and > 0";
    }
    const double pole = std::exp(-bandwidth_rad_s * sample_time_s);
    const auto Lc = place_current_estimator(discretise_observer(c, sample_time_s), {pole, pole, pole, pole},
                                            sample_time_s);
    for (double g : Lc) {
      if (!std::isfinite(g)) {
        char buf[200];
        std::snprintf(buf, sizeof buf,
                      "observer.bandwidth_rad_s: the designed gains are not finite at %g rad/s and Ts = %g s",
                      bandwidth_rad_s, sample_time_s);
        return buf;
      }
    }
    return {};
  }
  const DiscreteObserverModel m = discretise_observer(c, sample_time_s);
  // Eigenvalues in time-scaled coordinates: unscaled, the entries span 1e-10 .. 1e9 and an
  // unbalanced eigen-solver loses most digits.
  const Eigen::Vector4d s = time_scale(sample_time_s);
  const Mat4 E = s.cwiseInverse().asDiagonal() * to_eigen(error_dynamics(m, gains)) * s.asDiagonal();
  const Eigen::Vector4cd ev = Eigen::EigenSolver<Mat4>(E, false).eigenvalues();
  for (int i = 0; i < 4; ++i) {
    const double mag = std::abs(ev[i]);
    if (!(mag < 1.0 - kUnitCircleMargin)) {
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "observer.gains: the discrete error dynamics (I - Lc C) Phi are not stable "
                    "(eigenvalue %.6g%+.6gi has magnitude %.6g >= 1); all eigenvalues must lie "
                    "strictly inside the unit circle (magnitude < 1 - %.0e), or set "
                    "observer.bandwidth_rad_s",
                    ev[i].real(), ev[i].imag(), mag, kUnitCircleMargin);
      return buf;
    }
  }
  return {};
}

DiscreteHgeso::DiscreteHgeso(const model::Coefficients& c, const DiscreteHgesoParams& p, double sample_time_s,
                             double lead_samples)
    : c_(c), Ts_(sample_time_s) {
  if (const std::string err = p.validate(c, sample_time_s); !err.empty()) throw std::invalid_argument(err);
  if (!std::isfinite(lead_samples) || lead_samples < 0.0) {
    throw std::invalid_argument("observer lead_samples: must be finite and >= 0");
  }
  m_ = discretise_observer(c, Ts_);
  if (lead_samples > 0.0) {
    lead_ = discretise_observer(c, lead_samples * Ts_);
  } else {
    lead_.Phi = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
    lead_.Gamma = {0, 0, 0, 0};
  }
  for (std::size_t j = 0; j < eighths_.size(); ++j) {
    eighths_[j] = discretise_observer(c, static_cast<double>(j + 1) * Ts_ / 8.0);
  }
  if (p.gains_given()) {
    Lc_ = p.gains;
  } else {
    const double pole = std::exp(-p.bandwidth_rad_s * Ts_);
    Lc_ = place_current_estimator(m_, {pole, pole, pole, pole}, Ts_);
  }
}

void DiscreteHgeso::predict_with(const DiscreteObserverModel& m, double u_mA) noexcept {
  const double bu = model::beta(c_, z_[0], z_[1], z_[2], model::sgn(u_mA)) * u_mA;
  std::array<double, 4> n{};
  for (std::size_t i = 0; i < 4; ++i) {
    const double* row = &m.Phi[4 * i];
    n[i] = row[0] * z_[0] + row[1] * z_[1] + row[2] * z_[2] + row[3] * z_[3] + m.Gamma[i] * bu;
  }
  z_ = n;
}

void DiscreteHgeso::predict(double u_mA) noexcept { predict_with(m_, u_mA); }

void DiscreteHgeso::predict_over(double u_mA, double interval_s) noexcept {
  const double periods = interval_s / Ts_;
  if (periods >= 0.5 && periods <= 1.5) {
    predict_with(m_, u_mA);
    return;
  }
  const double q8 = std::round((periods < 11.0 ? periods : 11.0) * 8.0);
  const int q = q8 > 0.0 ? static_cast<int>(q8) : 0;
  for (int k = 0; k < q / 8; ++k) predict_with(m_, u_mA);
  if (q % 8 != 0) predict_with(eighths_[static_cast<std::size_t>(q % 8 - 1)], u_mA);
}

std::array<double, 4> DiscreteHgeso::predict_ahead(double u_mA) const noexcept {
  const double bu = model::beta(c_, z_[0], z_[1], z_[2], model::sgn(u_mA)) * u_mA;
  std::array<double, 4> n{};
  for (std::size_t i = 0; i < 4; ++i) {
    const double* row = &lead_.Phi[4 * i];
    n[i] = row[0] * z_[0] + row[1] * z_[1] + row[2] * z_[2] + row[3] * z_[3] + lead_.Gamma[i] * bu;
  }
  return n;
}

void DiscreteHgeso::correct(double y) noexcept {
  const double innov = y - z_[0];
  for (std::size_t i = 0; i < 4; ++i) z_[i] += Lc_[i] * innov;
}

}  // namespace ehs::rt

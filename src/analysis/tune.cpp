// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/analysis/tune.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "ehs/model/normal_form.hpp"

namespace ehs::analysis {

SensitivityGains sensitivity_gains(double wn, double zeta) {
  if (!std::isfinite(wn) || wn <= 0.0) throw std::invalid_argument("--wn: the natural frequency must be finite and > 0");
  if (!std::isfinite(zeta) || zeta < 1.0) {
    throw std::invalid_argument("--zeta: must be >= 1 (k1 and k2 are the roots of s^2 - 2 zeta w_n s + w_n^2, real "
                                "only for zeta >= 1; Step 5 prefers an overdamped response)");
  }
  const double root = wn * std::sqrt(zeta * zeta - 1.0);
  SensitivityGains g;
  g.k1_slow = zeta * wn - root;
  g.k2_fast = zeta * wn + root;
  g.k1_alt = g.k2_fast;
  g.k2_alt = g.k1_slow;
  return g;
}

std::complex<double> sensitivity(double k1, double k2, double w) noexcept {
  const std::complex<double> s(0.0, w);
  return 1.0 / (s * s + (k1 + k2) * s + k1 * k2);
}

namespace {
Eigen::Matrix4d a_eta(const rt::HgesoGains& g) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 4; ++i) A(i, 0) = -g.l[static_cast<std::size_t>(i)];
  A(0, 1) = A(1, 2) = A(2, 3) = 1.0;
  return A;
}

/// A^T P + P A = -C. The l_i span many decades (l4 = omega^4 eps^4), so the equation is solved in
/// balanced coordinates: with p = l4^(1/4) and T = diag(1, p, p^2, p^3), A = p T A1 T^-1 where A1
/// has O(1) entries, and P = T^-1 Q T^-1 with A1^T Q + Q A1 = -T C T / p (Kronecker form, 16 x 16).
Eigen::Matrix4d lyapunov_solve(const Eigen::Matrix4d& A, const Eigen::Matrix4d& C) {
  const double p = std::abs(A(3, 0)) > 0.0 ? std::pow(std::abs(A(3, 0)), 0.25) : 1.0;
  const Eigen::Vector4d t(1.0, p, p * p, p * p * p);
  Eigen::Matrix4d A1;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) A1(i, j) = A(i, j) / (p * t(i) / t(j));
  Eigen::Matrix<double, 16, 16> K = Eigen::Matrix<double, 16, 16>::Zero();
  const Eigen::Matrix4d At = A1.transpose();
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      K.block<4, 4>(4 * i, 4 * j) += I(i, j) * At;  // vec(A1^T Q) = (I (x) A1^T) vec Q (column-major)
      K.block<4, 4>(4 * i, 4 * j) += At(i, j) * I;  // vec(Q A1)   = (A1^T (x) I) vec Q
    }
  Eigen::Matrix<double, 16, 1> rhs;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) rhs(4 * j + i) = -t(i) * C(i, j) * t(j) / p;
  const Eigen::Matrix<double, 16, 1> v = K.fullPivLu().solve(rhs);
  Eigen::Matrix4d P;
  for (int j = 0; j < 4; ++j)
    for (int i = 0; i < 4; ++i) P(i, j) = v(4 * j + i) / (t(i) * t(j));
  return P;
}

/// (51) A^T P + P A = -I, with two steps of iterative refinement (residual in long double).
Eigen::Matrix4d lyapunov(const Eigen::Matrix4d& A) {
  Eigen::Matrix4d P = lyapunov_solve(A, Eigen::Matrix4d::Identity());
  for (int it = 0; it < 2; ++it) {
    Eigen::Matrix4d R;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        long double r = i == j ? 1.0L : 0.0L;
        for (int k = 0; k < 4; ++k) {
          r += static_cast<long double>(A(k, i)) * P(k, j) + static_cast<long double>(P(i, k)) * A(k, j);
        }
        R(i, j) = static_cast<double>(r);
      }
    P += lyapunov_solve(A, R);
  }
  return 0.5 * (P + P.transpose());
}

double gamma_a1(const model::Coefficients& c, double e) {
  // (44): A1 = e3 [-e^3 a1 h3, -e^2 (a1 + a2 h3 + a3 h2), -e (a2 + h3), 0] eta = e * row eta.
  const double r1 = e * e * c.a1 * c.h3, r2 = e * (c.a1 + c.a2 * c.h3 + c.a3 * c.h2), r3 = c.a2 + c.h3;
  return std::sqrt(r1 * r1 + r2 * r2 + r3 * r3);
}

double gamma_phi(const model::Coefficients& c, double e, const OperatingRange& r) {
  // (46)-(47): phi_eta = e3 e phi3 (a1 e^2 eta1 + a2 e eta2 + eta3),
  // |phi3| = b_u |u| / (sqrt(P_s - phi_a(z)) + sqrt(P_s - phi_a(z_hat))) <= b_u u_max / (2 sqrt((1 - f) P_s)).
  const double phi3 = c.bu * r.max_current_mA / (2.0 * std::sqrt((1.0 - r.max_load_pressure_fraction) * c.Ps));
  const double q1 = c.a1 * e * e, q2 = c.a2 * e;
  return phi3 * std::sqrt(q1 * q1 + q2 * q2 + 1.0);
}
}  // namespace

double lyapunov_residual(const rt::HgesoGains& g, const std::array<double, 16>& Pa) {
  const Eigen::Matrix4d A = a_eta(g);
  Eigen::Matrix4d P;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) P(i, j) = Pa[static_cast<std::size_t>(4 * i + j)];
  const Eigen::Matrix4d L = A.transpose() * P, R = P * A;
  // Entry-wise relative: |(A^T P + P A + I)_ij| / (|A^T P|_ij + |P A|_ij + |I_ij|), each product
  // summed in magnitude (sum_k |A_ki P_kj| ...), so rounding cannot hide behind cancellation.
  double worst = 0.0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) {
      double mag = (i == j) ? 1.0 : 0.0;
      for (int k = 0; k < 4; ++k) mag += std::abs(A(k, i) * P(k, j)) + std::abs(P(i, k) * A(k, j));
      const double r = std::abs(L(i, j) + R(i, j) + (i == j ? 1.0 : 0.0));
      if (mag > 0.0) worst = std::max(worst, r / mag);
    }
  return worst;
}

ObserverConditions observer_conditions(const model::PlantParams& plant, const rt::HgesoGains& g,
                                       const OperatingRange& range) {
  if (auto e = g.validate(); !e.empty()) throw std::invalid_argument(e);
  if (!(range.max_current_mA > 0.0) || !(range.max_load_pressure_fraction >= 0.0 && range.max_load_pressure_fraction < 1.0)) {
    throw std::invalid_argument("operating range: max current must be > 0 and the load pressure fraction in [0, 1)");
  }
  ObserverConditions o;
  o.gains = g;
  const Eigen::Matrix4d A = a_eta(g);
  const Eigen::EigenSolver<Eigen::Matrix4d> es(A);
  for (int i = 0; i < 4; ++i) o.eig_A_eta[static_cast<std::size_t>(i)] = es.eigenvalues()(i);
  const Eigen::Matrix4d P = lyapunov(A);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) o.P_eta[static_cast<std::size_t>(4 * i + j)] = P(i, j);
  o.lambda_max_P = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(P).eigenvalues().maxCoeff();
  const model::Coefficients c = model::derive_coefficients(plant);
  auto bound = [&](double e) { return 1.0 / (4.0 * o.lambda_max_P * (gamma_a1(c, e) + gamma_phi(c, e, range))); };
  o.gamma_A1 = gamma_a1(c, g.epsilon);
  o.gamma_phi = gamma_phi(c, g.epsilon, range);
  o.epsilon_bound = bound(g.epsilon);
  o.satisfied = g.epsilon < o.epsilon_bound;
  // The largest epsilon with epsilon < bound(epsilon); bound decreases with epsilon: bisection.
  double lo = 0.0, hi = std::max(g.epsilon, 1.0);
  while (hi < bound(hi) && hi < 1e6) hi *= 2.0;
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (mid < bound(mid) ? lo : hi) = mid;
  }
  o.epsilon_max = lo;
  return o;
}

}  // namespace ehs::analysis

// SPDX-License-Identifier: BSD-3-Clause
// rt::HgesoGains and rt::hgeso_derivative, eq. (38): Hurwitz refusal, pole placement by
// bandwidth, the injection scaling L_i = l_i / eps^i, the validate() rules, the right-hand side.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <complex>
#include <limits>

#include "ehs/model/normal_form.hpp"
#include "ehs/rt/hgeso.hpp"
#include "support/test_support.hpp"

using ehs::model::Coefficients;
using ehs::model::derive_coefficients;
using ehs::model::PlantParams;
using ehs::rt::hgeso_derivative;
using ehs::rt::HgesoGains;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// A_a - L C of the estimation error dynamics of (38) without the nonlinear terms: the 4x4
// integrator chain (ones on the superdiagonal) minus L times C = [1 0 0 0].
Eigen::Matrix4d error_matrix(const std::array<double, 4>& L) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  for (int i = 0; i < 3; ++i) A(i, i + 1) = 1.0;
  for (int i = 0; i < 4; ++i) A(i, 0) -= L[i];
  return A;
}

// Coefficients c0..c4 (c4 = 1) of det(sI - A) by the Faddeev-LeVerrier recursion, a computation
// independent of how the gains were formed.
std::array<double, 5> characteristic_polynomial(const Eigen::Matrix4d& A) {
  std::array<double, 5> c{};
  c[4] = 1.0;
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  for (int k = 1; k <= 4; ++k) {
    M = A * M + c[4 - k + 1] * Eigen::Matrix4d::Identity();
    c[4 - k] = -(A * M).trace() / k;
  }
  return c;
}

HgesoGains gains(double l1, double l2, double l3, double l4, double eps) {
  HgesoGains g;
  g.l = {l1, l2, l3, l4};
  g.epsilon = eps;
  return g;
}

}  // namespace

// docs/paper-deviations.md item 2: the gains printed in Table I give s^4 + 296 s^3 - 2.66e6 s^2 - 5.16e8 s - 2.59e7,
// which has negative coefficients, so A_eta is not Hurwitz. They must be refused, saying so.
TEST(Hgeso, TableIPrintedGainsAreRefusedAsNotHurwitz) {
  const std::string msg = gains(2.96e2, -2.66e6, -5.16e8, -2.59e7, 0.1).validate();
  EXPECT_TRUE(contains(msg, "not Hurwitz")) << msg;
  EXPECT_TRUE(contains(msg, "observer")) << msg;
  EXPECT_TRUE(contains(msg, "eigenvalue")) << msg;
}

// An unstable polynomial with a known root: (s - 1)(s + 2)^3 = s^4 + 5 s^3 + 6 s^2 - 4 s - 8.
// The message names the offending eigenvalue, 1.
TEST(Hgeso, NotHurwitzMessageNamesTheEigenvalue) {
  const std::string msg = gains(5, 6, -4, -8, 1.0).validate();
  EXPECT_TRUE(contains(msg, "not Hurwitz")) << msg;
  EXPECT_TRUE(contains(msg, "real part >= 0: 1+0i") || contains(msg, "real part >= 0: 1-0i")) << msg;
  // l4 = 0: an eigenvalue at the origin is not in the open left half-plane.
  EXPECT_TRUE(contains(gains(4, 6, 4, 0, 1.0).validate(), "not Hurwitz"));
  // Distinct stable roots: (s+1)(s+2)(s+3)(s+4) = s^4 + 10 s^3 + 35 s^2 + 50 s + 24.
  EXPECT_EQ(gains(10, 35, 50, 24, 1.0).validate(), "");
}

// from_bandwidth(w, eps) puts all four eigenvalues of A_a - L C at -w: the characteristic
// polynomial is (s + w)^4 = s^4 + 4w s^3 + 6w^2 s^2 + 4w^3 s + w^4. The coefficients are checked
// tightly; the eigenvalues, a 4-fold root and so ill-conditioned (perturbation ~ eps_mach^(1/4)),
// loosely.
TEST(Hgeso, FromBandwidthPlacesAllPolesAtMinusBandwidth) {
  for (double w : {100.0, 1000.0, 5000.0, 20000.0}) {
    for (double eps : {1.0, 0.1, 0.01}) {
      SCOPED_TRACE("bandwidth " + std::to_string(w) + " eps " + std::to_string(eps));
      const HgesoGains g = HgesoGains::from_bandwidth(w, eps);
      EXPECT_EQ(g.epsilon, eps);
      EXPECT_EQ(g.validate(), "");
      const Eigen::Matrix4d A = error_matrix(g.injection());
      const auto c = characteristic_polynomial(A);
      const double expected[5] = {w * w * w * w, 4 * w * w * w, 6 * w * w, 4 * w, 1.0};
      for (int k = 0; k < 5; ++k) EXPECT_NEAR(c[k], expected[k], 1e-12 * expected[k]) << "s^" << k;
      // Eigenvalues: the entries of A span 1 .. w^4, so balance it first by the similarity
      // T = diag(1, w, w^2, w^3): T^-1 A T / w is the companion matrix of (s + 1)^4, whatever w.
      // Its 4-fold root is still ill-conditioned (~ eps_mach^(1/4)); measured error 1e-4.
      const Eigen::Matrix4d T = Eigen::Vector4d(1.0, w, w * w, w * w * w).asDiagonal();
      const Eigen::Matrix4d B = T.inverse() * A * T / w;
      const Eigen::Vector4cd ev = Eigen::EigenSolver<Eigen::Matrix4d>(B, false).eigenvalues();
      for (int i = 0; i < 4; ++i) EXPECT_LT(std::abs(ev[i] + 1.0), 2e-3) << ev[i] * w;
      EXPECT_LT(std::abs(ev.mean() + 1.0), 1e-12) << ev.mean() * w;
      // A_eta (43) itself has its poles at -w eps (the gains as printed, before scaling).
      const auto ca = characteristic_polynomial(error_matrix(g.l));
      const double we = w * eps;
      EXPECT_NEAR(ca[0], we * we * we * we, 1e-12 * we * we * we * we);
      EXPECT_NEAR(ca[3], 4 * we, 1e-12 * we);
    }
  }
}

TEST(Hgeso, DefaultIsBandwidth5000Epsilon01) {
  const HgesoGains d;
  const HgesoGains b = HgesoGains::from_bandwidth(5000.0);
  for (int i = 0; i < 4; ++i) EXPECT_DOUBLE_EQ(d.l[i], b.l[i]);
  EXPECT_EQ(d.epsilon, 0.1);
  EXPECT_EQ(b.epsilon, 0.1);
  EXPECT_DOUBLE_EQ(d.l[0], 2000.0);  // 4 * 500
  EXPECT_DOUBLE_EQ(d.l[3], 6.25e10);  // 500^4
}

// Tier 1: L_i = l_i / eps^i.
TEST(Hgeso, InjectionScaling) {
  const auto L = gains(1, 2, 3, 4, 0.5).injection();
  EXPECT_DOUBLE_EQ(L[0], 2.0);
  EXPECT_DOUBLE_EQ(L[1], 8.0);
  EXPECT_DOUBLE_EQ(L[2], 24.0);
  EXPECT_DOUBLE_EQ(L[3], 64.0);
  const auto L1 = gains(10, 35, 50, 24, 1.0).injection();
  EXPECT_EQ(L1[0], 10.0);
  EXPECT_EQ(L1[3], 24.0);
  // The bandwidth design: L = (4 w, 6 w^2, 4 w^3, w^4), independent of eps.
  const auto Lb = HgesoGains::from_bandwidth(5000.0, 0.01).injection();
  EXPECT_NEAR(Lb[0], 2.0e4, 1e-9);
  EXPECT_NEAR(Lb[1] / 1.5e8, 1.0, 1e-14);
  EXPECT_NEAR(Lb[2] / 5.0e11, 1.0, 1e-14);
  EXPECT_NEAR(Lb[3] / 6.25e14, 1.0, 1e-14);
}

// One test per rule of HgesoGains::validate.
TEST(Hgeso, ValidateRejectsBadEpsilon) {
  for (double bad : {0.0, -0.1, std::nan(""), kInf}) {
    HgesoGains g;
    g.epsilon = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(g.validate("observer."), "observer.epsilon", "must be finite and > 0")) << bad;
  }
}

TEST(Hgeso, ValidateRejectsNonFiniteGains) {
  for (int i = 0; i < 4; ++i) {
    for (double bad : {std::nan(""), kInf, -kInf}) {
      HgesoGains g;
      g.l[i] = bad;
      EXPECT_TRUE(ehs::test::names_field_and_rule(g.validate("observer."), "observer.l" + std::to_string(i + 1), "must be finite")) << bad;
    }
  }
}

// Tier 1: (38) by hand. L = (1, 2, 3, 4), z_hat = (0.01, 0.1, 2, 5), y = 0.011 (innovation 1e-3):
//   dz1 = z2 + L1 1e-3,  dz2 = z3 + L2 1e-3,  dz3 = d_hat + alpha + beta(z, sgn u) u + L3 1e-3,
//   dz4 = L4 1e-3,
// alpha = -a1 h3 z1 - (a1 + a2 h3 + a3 h2) z2 - (a2 + h3) z3 and, with P_L = (a1 z1 + a2 z2 + z3)/a3
// = 17 / 4.812e-5 Pa, beta = a3 b_u sqrt(P_s -+ P_L) for u = +-3 mA.
TEST(Hgeso, DerivativeByHand) {
  const Coefficients c = derive_coefficients(PlantParams{});
  const std::array<double, 4> L{1, 2, 3, 4};
  const std::array<double, 4> zh{0.01, 0.1, 2.0, 5.0};
  const double alpha = -500.0 * c.h3 * 0.01 - (500.0 + 100.0 * c.h3 + 4.812e-5 * c.h2) * 0.1 - (100.0 + c.h3) * 2.0;
  const double PL = (5.0 + 10.0 + 2.0) / 4.812e-5;
  for (double u : {3.0, -3.0, 0.0}) {
    SCOPED_TRACE(u);
    const auto dz = hgeso_derivative(c, L, zh, 0.011, u);
    const double beta = 4.812e-5 * c.bu * std::sqrt(12e6 - ehs::model::sgn(u) * PL);
    EXPECT_NEAR(dz[0], 0.1 + 1e-3, 1e-15);
    EXPECT_NEAR(dz[1], 2.0 + 2e-3, 1e-14);
    EXPECT_NEAR(dz[2], 5.0 + alpha + beta * u + 3e-3, 1e-9 * (std::abs(alpha) + std::abs(beta * u)));
    EXPECT_NEAR(dz[3], 4e-3, 1e-15);
  }
  // No innovation, no input, at rest: the chain only, dz = (z2, z3, d_hat, 0).
  const auto rest = hgeso_derivative(c, L, {0.0, 0.0, 0.0, 7.0}, 0.0, 0.0);
  EXPECT_EQ(rest[0], 0.0);
  EXPECT_EQ(rest[1], 0.0);
  EXPECT_EQ(rest[2], 7.0);
  EXPECT_EQ(rest[3], 0.0);
}

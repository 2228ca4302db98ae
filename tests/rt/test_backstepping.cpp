// SPDX-License-Identifier: BSD-3-Clause
// rt::backstepping_law, eq. (55) with (13)-(15): the analytic derivatives [D1]-[D3], the sign
// resolution, the closed-loop error dynamics (16), the k_d bound, validate().
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "ehs/model/normal_form.hpp"
#include "ehs/rt/backstepping.hpp"
#include "../../src/sim/ode.hpp"
#include "support/test_support.hpp"

using ehs::model::Coefficients;
using ehs::model::derive_coefficients;
using ehs::model::PlantParams;
using ehs::rt::backstepping_law;
using ehs::rt::BacksteppingGains;
using ehs::rt::BacksteppingTerms;
using ehs::rt::Reference;
using ehs::rt::ReferenceKind;
using ehs::rt::ReferenceParams;
using ehs::rt::ReferenceSample;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr double kPi = std::numbers::pi;

ReferenceParams sine(double A, double f, double phase, double offset) {
  ReferenceParams p;
  p.kind = ReferenceKind::Sine;
  p.amplitude_m = A;
  p.frequency_Hz = f;
  p.phase_rad = phase;
  p.offset_m = offset;
  return p;
}

// A smooth trajectory z1(t) = a0 + a1 sin(w1 t + p1) + a2 sin(w2 t + p2) with z2 = z1', z3 = z1'',
// so that it satisfies dz1 = z2, dz2 = z3, the premise of [D1]-[D3].
struct Trajectory {
  double a0, a1, w1, p1, a2, w2, p2;
  std::array<double, 3> at(double t) const {
    const double s1 = std::sin(w1 * t + p1), c1 = std::cos(w1 * t + p1);
    const double s2 = std::sin(w2 * t + p2), c2 = std::cos(w2 * t + p2);
    return {a0 + a1 * s1 + a2 * s2, a1 * w1 * c1 + a2 * w2 * c2, -a1 * w1 * w1 * s1 - a2 * w2 * w2 * s2};
  }
};

}  // namespace

// Tier 1: one evaluation by hand. Nominal plant, Table I gains (k3 = 350, k4 = 1, v = 1e-3),
// z_hat = (1 mm, 0, 0, 0), reference identically 0:
//   e1 = 1e-3, z2d = -k1 e1 = -0.3, e2 = 0.3, dz2d = 0, z3d = -k2 e2 = -150, e3 = 150, dz3d = 0,
//   k_d = sqrt(v), alpha = -a1 h3 z1 = -0.5 h3,
//   u_n = -alpha - k3 e3 + dz3d - d_hat - k_d e3 = 0.5 h3 - 52500 - 150 sqrt(1e-3),
//   beta_u = a3 b_u sqrt(P_s + (a1 z1)/a3)  (u_n < 0, so sgn(u_n) = -1 and the drop is P_s + P_L).
TEST(Backstepping, HandComputedEvaluation) {
  const Coefficients c = derive_coefficients(PlantParams{});
  const BacksteppingGains g;
  const BacksteppingTerms t = backstepping_law(c, g, {1e-3, 0.0, 0.0, 0.0}, ReferenceSample{});
  EXPECT_DOUBLE_EQ(t.e1, 1e-3);
  EXPECT_DOUBLE_EQ(t.z2d, -0.3);
  EXPECT_DOUBLE_EQ(t.e2, 0.3);
  EXPECT_EQ(t.dz2d, 0.0);
  EXPECT_DOUBLE_EQ(t.z3d, -150.0);
  EXPECT_DOUBLE_EQ(t.e3, 150.0);
  EXPECT_EQ(t.dz3d, 0.0);
  EXPECT_DOUBLE_EQ(t.k_d, std::sqrt(1e-3));
  const double u_n = 0.5 * c.h3 - 52500.0 - 150.0 * std::sqrt(1e-3);
  EXPECT_DOUBLE_EQ(t.u_n, u_n);
  const double PL = 500.0 * 1e-3 / 4.812e-5;  // a1 z1 / a3 = 10390.69 Pa
  const double beta_u = 4.812e-5 * c.bu * std::sqrt(12e6 + PL);
  EXPECT_NEAR(t.beta_u, beta_u, 1e-12 * beta_u);
  EXPECT_NEAR(t.u_mA, u_n / beta_u, 1e-12 * std::abs(u_n / beta_u));
  EXPECT_LT(t.u_mA, 0.0);
}

// Tier 1: at rest on a zero reference, u_n = 0 exactly; sgn(0) = 0, so beta_u = a3 b_u sqrt(P_s)
// and u = 0.
TEST(Backstepping, AtRestCommandsZero) {
  const Coefficients c = derive_coefficients(PlantParams{});
  const BacksteppingTerms t = backstepping_law(c, BacksteppingGains{}, {0, 0, 0, 0}, ReferenceSample{});
  EXPECT_EQ(t.u_n, 0.0);
  EXPECT_DOUBLE_EQ(t.beta_u, c.a3 * c.bu * std::sqrt(c.Ps));
  EXPECT_EQ(t.u_mA, 0.0);
}

// Tier 3: [D1] and [D3] against five-point central differences of z2d(t) and z3d(t) along random
// smooth trajectories with dz1 = z2, dz2 = z3, a random sine reference and random gains.
TEST(Backstepping, VirtualControlDerivativesMatchFiniteDifferences) {
  const auto cases = ehs::test::SeededCases::from_env(20260201, 300);
  ehs::test::Draw draw(cases.seed);
  const Coefficients c = derive_coefficients(PlantParams{});
  for (int i = 0; i < cases.count; ++i) {
    SCOPED_TRACE(cases.replay(i));
    const Trajectory z{draw(-0.01, 0.01), draw(-0.02, 0.02), draw(0.5, 60.0), draw(-kPi, kPi),
                       draw(-0.005, 0.005), draw(0.5, 60.0), draw(-kPi, kPi)};
    const Reference ref(sine(draw(-0.03, 0.03), draw(0.05, 8.0), draw(-kPi, kPi), draw(-0.01, 0.01)));
    BacksteppingGains g;
    g.k1 = draw(1.0, 1000.0);
    g.k2 = draw(1.0, 1000.0);
    g.k3 = draw(1.0, 1000.0);
    g.k4 = draw(0.0, 2.0);
    const double dhat = draw(-1e5, 1e5);
    auto law = [&](double t) {
      const auto zz = z.at(t);
      return backstepping_law(c, g, {zz[0], zz[1], zz[2], dhat}, ref.at(t));
    };
    const double t = draw(0.0, 5.0);
    const double h = 1e-4;
    const BacksteppingTerms at = law(t);
    const ReferenceSample r = ref.at(t);
    const auto zz = z.at(t);
    const double fd2 = ehs::test::central_difference([&](double x) { return law(x).z2d; }, t, h);
    const double fd3 = ehs::test::central_difference([&](double x) { return law(x).z3d; }, t, h);
    // Scales: the sum of the magnitudes of the terms of [D1] and [D3].
    const double s2 = g.k1 * (std::abs(zz[1]) + std::abs(r.rd)) + std::abs(r.rdd);
    const double s3 = g.k2 * (std::abs(zz[2]) + std::abs(at.dz2d)) + g.k1 * (std::abs(zz[2]) + std::abs(r.rdd)) +
                      std::abs(r.rddd);
    EXPECT_NEAR(at.dz2d, fd2, 1e-8 * s2) << "t = " << t;
    EXPECT_NEAR(at.dz3d, fd3, 1e-8 * s3) << "t = " << t;
  }
}

// Tier 3: the sign resolution (14)-(15) at random states (load pressures up to 0.9 P_s of either
// sign, so beta(z, +1) and beta(z, -1) differ): beta_u = beta(z, sgn(u_n)), u beta_u = u_n,
// sgn(u) = sgn(u_n), beta_u > 0 and finite.
TEST(Backstepping, SignResolution) {
  const auto cases = ehs::test::SeededCases::from_env(20260202, 1000);
  ehs::test::Draw draw(cases.seed);
  const Coefficients c = derive_coefficients(PlantParams{});
  int positive = 0, negative = 0;
  for (int i = 0; i < cases.count; ++i) {
    SCOPED_TRACE(cases.replay(i));
    const double z1 = draw(-0.04, 0.04), z2 = draw(-0.3, 0.3);
    const double PL = draw(-0.9, 0.9) * c.Ps;
    const double z3 = c.a3 * PL - c.a1 * z1 - c.a2 * z2;  // so that load_pressure_from_z = PL
    ReferenceSample r{draw(-0.02, 0.02), draw(-0.3, 0.3), draw(-10.0, 10.0), draw(-100.0, 100.0)};
    const BacksteppingTerms t = backstepping_law(c, BacksteppingGains{}, {z1, z2, z3, draw(-1e5, 1e5)}, r);
    const double s = ehs::model::sgn(t.u_n);
    EXPECT_EQ(t.beta_u, ehs::model::beta(c, z1, z2, z3, s));
    EXPECT_NE(t.beta_u, ehs::model::beta(c, z1, z2, z3, -s));
    EXPECT_GT(t.beta_u, 0.0);
    EXPECT_TRUE(std::isfinite(t.beta_u));
    EXPECT_NEAR(t.u_mA * t.beta_u, t.u_n, 4 * std::numeric_limits<double>::epsilon() * std::abs(t.u_n));
    EXPECT_EQ(ehs::model::sgn(t.u_mA), s);
    (s > 0 ? positive : negative)++;
  }
  // Both branches were exercised.
  EXPECT_GT(positive, cases.count / 10);
  EXPECT_GT(negative, cases.count / 10);
}

// Tier 2: with z_hat equal to the true z and d_hat equal to a constant true d, (55) makes the
// normal form (8) follow the linear error dynamics
//   de1 = -k1 e1 + e2,  de2 = -k2 e2 + e3,  de3 = -(k3 + k_d) e3                       (16)
// with k_d = k4 sqrt(d^2 + v) constant. Integrate (8) closed by (55) with the project's ODE loop
// and compare e(t) with expm(M t) e(0). This checks [D1]-[D3] along real motion, not by algebra.
TEST(Backstepping, ClosedLoopErrorDynamicsAreEq16) {
  const Coefficients c = derive_coefficients(PlantParams{});
  const BacksteppingGains g;  // 300, 500, 350, 1, 1e-3
  const double d = 2000.0;    // [m/s^3]
  const Reference ref(sine(0.02, 0.5, 0.0, 0.0));
  auto law = [&](const std::array<double, 3>& z, double t) {
    return backstepping_law(c, g, {z[0], z[1], z[2], d}, ref.at(t));
  };
  auto rhs = [&](const std::array<double, 3>& z, std::array<double, 3>& dz, double t) {
    const double u = law(z, t).u_mA;
    dz = {z[1], z[2], ehs::model::alpha(c, z[0], z[1], z[2]) +
                          ehs::model::beta(c, z[0], z[1], z[2], ehs::model::sgn(u)) * u + d};
  };
  const std::array<double, 3> z0{1e-3, 0.0, 0.0};
  const BacksteppingTerms t0 = law(z0, 0.0);
  const Eigen::Vector3d e0(t0.e1, t0.e2, t0.e3);
  const double kd = std::sqrt(d * d + g.v);
  ASSERT_DOUBLE_EQ(t0.k_d, kd);
  Eigen::Matrix3d M;
  M << -g.k1, 1.0, 0.0, 0.0, -g.k2, 1.0, 0.0, 0.0, -(g.k3 + kd);

  double worst[3] = {0, 0, 0};
  std::size_t rows = 0;
  const ehs::sim::OdeTolerances tol{1e-10, 1e-12, 1e-8};
  (void)ehs::sim::integrate_dense<3>(
      rhs, z0, 0.02, 1e-4, tol,
      [&](double t, const std::array<double, 3>& z) {
        const BacksteppingTerms tt = law(z, t);
        const Eigen::Matrix3d Mt = M * t;
        const Eigen::Vector3d exact = Mt.exp() * e0;
        worst[0] = std::max(worst[0], std::abs(tt.e1 - exact[0]));
        worst[1] = std::max(worst[1], std::abs(tt.e2 - exact[1]));
        worst[2] = std::max(worst[2], std::abs(tt.e3 - exact[2]));
        ++rows;
      },
      [](double, const std::array<double, 3>&) { return false; });
  EXPECT_EQ(rows, 201u);
  // Relative to the initial errors (1e-3 m, 0.24 m/s, 1.7e2 m/s^2), at a solver tolerance of 1e-10.
  EXPECT_LT(worst[0], 1e-8 * std::abs(e0[0])) << worst[0];
  EXPECT_LT(worst[1], 1e-8 * std::abs(e0[1])) << worst[1];
  EXPECT_LT(worst[2], 1e-8 * std::abs(e0[2])) << worst[2];
}

// (13): k4 = 0 disables the nonlinear gain whatever d_hat is; kd_max_rad_s caps k_d.
TEST(Backstepping, NonlinearGainAndItsBound) {
  const Coefficients c = derive_coefficients(PlantParams{});
  const std::array<double, 4> zh{1e-3, 0.01, 5.0, 0.0};
  BacksteppingGains g;
  g.k4 = 0.0;
  for (double dhat : {0.0, 1e5, -3e7, 1e200}) {
    auto z = zh;
    z[3] = dhat;
    const BacksteppingTerms t = backstepping_law(c, g, z, ReferenceSample{});
    EXPECT_EQ(t.k_d, 0.0) << dhat;
    EXPECT_TRUE(std::isfinite(t.u_mA)) << dhat;
  }
  g = BacksteppingGains{};
  auto z = zh;
  z[3] = -1e5;
  EXPECT_DOUBLE_EQ(backstepping_law(c, g, z, ReferenceSample{}).k_d, std::sqrt(1e10 + 1e-3));
  g.k4 = 2.5;
  EXPECT_DOUBLE_EQ(backstepping_law(c, g, z, ReferenceSample{}).k_d, 2.5 * std::sqrt(1e10 + 1e-3));
  g.kd_max_rad_s = 500.0;
  EXPECT_EQ(backstepping_law(c, g, z, ReferenceSample{}).k_d, 500.0);
  z[3] = 10.0;  // 2.5 sqrt(100.001) = 25.0 < 500: the bound is inactive
  EXPECT_DOUBLE_EQ(backstepping_law(c, g, z, ReferenceSample{}).k_d, 2.5 * std::sqrt(100.001));
  g.kd_max_rad_s = 0.0;
  EXPECT_EQ(backstepping_law(c, g, z, ReferenceSample{}).k_d, 0.0);

  // k_d enters u_n as -k_d e3: the same state with and without the gain differs by k_d e3.
  g = BacksteppingGains{};
  z[3] = 4e4;
  const BacksteppingTerms on = backstepping_law(c, g, z, ReferenceSample{});
  g.k4 = 0.0;
  const BacksteppingTerms off = backstepping_law(c, g, z, ReferenceSample{});
  EXPECT_NEAR(on.u_n - off.u_n, -on.k_d * on.e3, 1e-9 * std::abs(on.k_d * on.e3));
}

TEST(Backstepping, DefaultGainsAreTableIAsRead) {
  const BacksteppingGains g;
  EXPECT_EQ(g.k1, 300.0);
  EXPECT_EQ(g.k2, 500.0);
  EXPECT_EQ(g.k3, 350.0);
  EXPECT_EQ(g.k4, 1.0);
  EXPECT_EQ(g.v, 0.001);
  EXPECT_EQ(g.validate(), "");
  BacksteppingGains off;
  off.k4 = 0.0;
  EXPECT_EQ(off.validate(), "");  // 0 disables the nonlinear gain: allowed
}

// One test per rule of BacksteppingGains::validate.
TEST(Backstepping, ValidateRejectsBadK1K2K3) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (double bad : {0.0, -1.0, nan, kInf}) {
    BacksteppingGains g;
    g.k1 = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(g.validate("controller."), "controller.k1", "must be finite and > 0")) << bad;
    g = BacksteppingGains{};
    g.k2 = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(g.validate("controller."), "controller.k2", "must be finite and > 0")) << bad;
    g = BacksteppingGains{};
    g.k3 = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(g.validate("controller."), "controller.k3", "must be finite and > 0")) << bad;
  }
}

TEST(Backstepping, ValidateRejectsBadK4) {
  for (double bad : {-1e-9, std::nan(""), kInf}) {
    BacksteppingGains g;
    g.k4 = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(g.validate("controller."), "controller.k4", "must be finite and >= 0")) << bad;
  }
}

TEST(Backstepping, ValidateRejectsBadV) {
  for (double bad : {0.0, -1e-3, std::nan(""), kInf}) {
    BacksteppingGains g;
    g.v = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(g.validate("controller."), "controller.v", "must be finite and > 0")) << bad;
  }
}

TEST(Backstepping, ValidateRejectsBadKdMax) {
  for (double bad : {-1.0, std::nan("")}) {
    BacksteppingGains g;
    g.kd_max_rad_s = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(g.validate("controller."), "controller.kd_max_rad_s", "must be >= 0")) << bad;
  }
  BacksteppingGains g;
  g.kd_max_rad_s = 0.0;
  EXPECT_EQ(g.validate(), "");
  g.kd_max_rad_s = kInf;  // the default: unbounded
  EXPECT_EQ(g.validate(), "");
}

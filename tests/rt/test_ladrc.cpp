// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/ladrc.hpp"

using namespace ehs;
using namespace ehs::rt;

namespace {

Eigen::MatrixXd error_matrix(const DiscreteLinearEso& eso) {
  const int N = eso.order() + 1;
  Eigen::MatrixXd Phi(N, N), M(N, N);
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) Phi(i, j) = eso.phi()[static_cast<std::size_t>(4 * i + j)];
  Eigen::VectorXd L(N);
  for (int i = 0; i < N; ++i) L(i) = eso.gains()[static_cast<std::size_t>(i)];
  M = Phi - L * Phi.row(0);  // (I - Lc C) Phi
  return M;
}

double factorial(int k) { return k <= 1 ? 1.0 : k * factorial(k - 1); }

}  // namespace

// Miklosovic, Radke and Gao (2006): closed-form current-estimator gains for N = 2 and 3;
// for every order all eigenvalues of (I - Lc C) Phi sit at beta = exp(-omega_o Ts).
TEST(Ladrc, CurrentEstimatorGainsMatchClosedFormsAndPlaceThePoles) {
  const double Ts = 1e-3, wo = 800.0, beta = std::exp(-wo * Ts);
  const DiscreteLinearEso e1(1, Ts, 3.0, wo);
  EXPECT_NEAR(e1.gains()[0], 1.0 - beta * beta, 1e-12);
  EXPECT_NEAR(e1.gains()[1] / ((1.0 - beta) * (1.0 - beta) / Ts), 1.0, 1e-10);
  const DiscreteLinearEso e2(2, Ts, 3.0, wo);
  EXPECT_NEAR(e2.gains()[0], 1.0 - beta * beta * beta, 1e-12);
  EXPECT_NEAR(e2.gains()[1] / (1.5 / Ts * (1.0 - beta) * (1.0 - beta) * (1.0 + beta)), 1.0, 1e-10);
  EXPECT_NEAR(e2.gains()[2] / (std::pow(1.0 - beta, 3) / (Ts * Ts)), 1.0, 1e-10);
  for (int n = 1; n <= 3; ++n) {
    const DiscreteLinearEso e(n, Ts, 3.0, wo);
    const int N = n + 1;
    const Eigen::MatrixXd M = error_matrix(e);
    // Scaled so that entries are O(1): (M - beta I)^N must vanish (all eigenvalues at beta).
    Eigen::MatrixXd S = Eigen::MatrixXd::Zero(N, N);
    for (int i = 0; i < N; ++i) S(i, i) = std::pow(Ts, i);
    const Eigen::MatrixXd Ms = S * M * S.inverse();
    Eigen::MatrixXd P = Eigen::MatrixXd::Identity(N, N);
    for (int i = 0; i < N; ++i) P = P * (Ms - beta * Eigen::MatrixXd::Identity(N, N));
    EXPECT_LT(P.cwiseAbs().maxCoeff(), 1e-10) << "order " << n;
    // Phi and Gamma: exact ZOH of the integrator chain.
    EXPECT_DOUBLE_EQ(e.phi()[static_cast<std::size_t>(N - 1)], std::pow(Ts, N - 1) / factorial(N - 1));
    EXPECT_DOUBLE_EQ(e.gamma()[0], 3.0 * std::pow(Ts, n) / factorial(n));
    EXPECT_DOUBLE_EQ(e.gamma()[static_cast<std::size_t>(n)], 0.0);
  }
}

// First samples by hand, order 1: Ts = 0.01, b0 = 2, omega_c = 5, omega_o = 50, r = 1.
TEST(Ladrc, HandComputedStepOrderOne) {
  const double Ts = 0.01, b0 = 2.0, wc = 5.0, beta = std::exp(-0.5);
  DiscreteLinearEso eso(1, Ts, b0, 50.0);
  const ReferenceSample r{1.0, 0.0, 0.0, 0.0};
  eso.initialise(0.0);
  const double u0 = ladrc_law(1, wc, b0, eso.state(), r, true);
  EXPECT_DOUBLE_EQ(u0, 5.0 * 1.0 / 2.0);
  // Next sample: y = 0.04. Prediction (0 + b0 Ts u0, 0) = (0.05, 0), innovation -0.01.
  eso.update(0.04, u0);
  const double L1 = 1.0 - beta * beta, L2 = (1.0 - beta) * (1.0 - beta) / Ts;
  EXPECT_NEAR(eso.state()[0], 0.05 - 0.01 * L1, 1e-15);
  EXPECT_NEAR(eso.state()[1], -0.01 * L2, 1e-13);
  const double u1 = ladrc_law(1, wc, b0, eso.state(), r, true);
  EXPECT_NEAR(u1, (5.0 * (1.0 - (0.05 - 0.01 * L1)) + 0.01 * L2) / 2.0, 1e-12);
  // Feedforward: r' enters as r'/b0 for n = 1; switched off it is ignored.
  const ReferenceSample moving{0.0, 0.3, 0.0, 0.0};
  eso.initialise(0.0);
  EXPECT_DOUBLE_EQ(ladrc_law(1, wc, b0, eso.state(), moving, true), 0.15);
  EXPECT_DOUBLE_EQ(ladrc_law(1, wc, b0, eso.state(), moving, false), 0.0);
}

// Order 2 by hand: gains K = (wc^2, 2 wc), prediction with Gamma = (b0 Ts^2/2, b0 Ts, 0).
TEST(Ladrc, HandComputedStepOrderTwo) {
  const double Ts = 0.01, b0 = 2.0, wc = 5.0;
  DiscreteLinearEso eso(2, Ts, b0, 50.0);
  const ReferenceSample r{1.0, 0.0, 0.0, 0.0};
  eso.initialise(0.2);
  const double u0 = ladrc_law(2, wc, b0, eso.state(), r, true);
  EXPECT_DOUBLE_EQ(u0, 25.0 * 0.8 / 2.0);
  eso.predict(u0);
  EXPECT_NEAR(eso.state()[0], 0.2 + b0 * Ts * Ts / 2.0 * u0, 1e-15);
  EXPECT_NEAR(eso.state()[1], b0 * Ts * u0, 1e-15);
  EXPECT_DOUBLE_EQ(eso.state()[2], 0.0);
  const std::array<double, 4> x{0.5, 0.1, -3.0, 0.0};
  EXPECT_NEAR(ladrc_law(2, wc, b0, x, ReferenceSample{1.0, 0.2, 0.7, 0.0}, true),
              (25.0 * 0.5 + 10.0 * 0.1 + 0.7 + 3.0) / 2.0, 1e-12);
}

namespace {

// Plant y^(n) = b (u + d) (a chain of n integrators), exact ZOH; ADRC of order n on it.
struct ChainRun {
  double max_dev = 0;  ///< max |y - designed response|
  double y_end = 0;
};

ChainRun run_chain(int n, double b, double b0, double d, double wc, double wo, double Ts, double T) {
  DiscreteLinearEso eso(n, Ts, b0, wo);
  const ReferenceSample r{1.0, 0.0, 0.0, 0.0};
  double s[3] = {0, 0, 0};
  ChainRun out;
  double u = 0.0;
  const int steps = static_cast<int>(std::lround(T / Ts));
  for (int k = 0; k <= steps; ++k) {
    const double t = k * Ts;
    if (k == 0) {
      eso.initialise(s[0]);
    } else {
      eso.update(s[0], u);
    }
    // designed response: all n poles at -wc, 1 - e^{-wc t} sum_{j<n} (wc t)^j / j!
    double sum = 0, term = 1;
    for (int j = 0; j < n; ++j) {
      sum += term;
      term *= wc * t / (j + 1);
    }
    const double y_design = 1.0 - std::exp(-wc * t) * sum;
    out.max_dev = std::max(out.max_dev, std::fabs(s[0] - y_design));
    u = ladrc_law(n, wc, b0, eso.state(), r, true);
    // exact ZOH of the chain: s_i += sum_{j>i} s_j Ts^(j-i)/(j-i)! + b (u + d) Ts^(n-i)/(n-i)!
    double next[3];
    for (int i = 0; i < n; ++i) {
      double v = 0, f = 1;
      for (int j = i; j < n; ++j) {
        v += s[j] * std::pow(Ts, j - i) / f;
        f *= (j - i + 1);
      }
      double fn = 1;
      for (int q = 2; q <= n - i; ++q) fn *= q;
      next[i] = v + b * (u + d) * std::pow(Ts, n - i) / fn;
    }
    for (int i = 0; i < n; ++i) s[i] = next[i];
  }
  out.y_end = s[0];
  return out;
}

}  // namespace

// Known answer: with b = b0, no disturbance and the observer started at the true state, the
// estimation error stays zero and the step response is that of the designed poles at -omega_c
// (up to the sampling, O(omega_c Ts)).
TEST(Ladrc, ChainOfIntegratorsFollowsTheDesignedPoles) {
  for (int n = 1; n <= 3; ++n) {
    const ChainRun r = run_chain(n, 50.0, 50.0, 0.0, 10.0, 100.0, 1e-3, 3.0);
    EXPECT_LT(r.max_dev, 0.01) << "order " << n;
    // Halving Ts halves the deviation (first order in Ts: the ZOH).
    const ChainRun h = run_chain(n, 50.0, 50.0, 0.0, 10.0, 100.0, 0.5e-3, 3.0);
    EXPECT_NEAR(r.max_dev / h.max_dev, 2.0, 0.2) << "order " << n;
  }
}

// The ESO's purpose: a wrong b0 (30 % off) and a constant input disturbance leave no offset.
TEST(Ladrc, RejectsConstantDisturbanceAndGainError) {
  for (int n = 1; n <= 3; ++n) {
    const ChainRun r = run_chain(n, 65.0, 50.0, 0.2, 10.0, 100.0, 1e-3, 8.0);
    EXPECT_NEAR(r.y_end, 1.0, 1e-6) << "order " << n;
  }
}

TEST(Ladrc, DefaultB0IsTheOrderNAsymptoteOfTheValveCylinder) {
  const auto c = model::derive_coefficients(model::PlantParams{});
  const double Kq = c.bu * std::sqrt(c.Ps) / c.h2;  // no-load velocity per mA
  EXPECT_NEAR(ladrc_default_b0(c, 1), Kq, 1e-15);
  EXPECT_NEAR(Kq, 0.0103, 1e-4);
  EXPECT_NEAR(ladrc_default_b0(c, 2), Kq * std::sqrt(c.a3 * c.h2), 1e-9);
  EXPECT_NEAR(ladrc_default_b0(c, 3) / (c.a3 * c.bu * std::sqrt(c.Ps)), 1.0, 1e-12);
  LadrcControllerParams p;
  p.ladrc.order = 2;
  EXPECT_NEAR(LadrcController(p).b0(), ladrc_default_b0(c, 2), 1e-12);
  p.ladrc.b0 = 7.0;
  EXPECT_DOUBLE_EQ(LadrcController(p).b0(), 7.0);
}

TEST(Ladrc, ValidateNamesFieldAndRule) {
  auto msg = [](const LadrcControllerParams& p) {
    try {
      LadrcController c(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  LadrcControllerParams p;
  EXPECT_EQ(p.validate(), "");
  p.ladrc.order = 4;
  EXPECT_NE(msg(p).find("ladrc.order: must be in 1..3 (got 4)"), std::string::npos);
  p = {};
  p.ladrc.order = 0;
  EXPECT_NE(msg(p).find("ladrc.order"), std::string::npos);
  p = {};
  p.axis.sample_time_s = -1e-3;
  EXPECT_NE(msg(p).find("axis.sample_time_s"), std::string::npos);
  p = {};
  p.ladrc.controller_bandwidth_rad_s = 0.0;
  EXPECT_NE(msg(p).find("ladrc.controller_bandwidth_rad_s"), std::string::npos);
  p = {};
  p.ladrc.observer_bandwidth_rad_s = NAN;
  EXPECT_NE(msg(p).find("ladrc.observer_bandwidth_rad_s"), std::string::npos);
  p = {};
  p.ladrc.b0 = INFINITY;
  EXPECT_NE(msg(p).find("ladrc.b0"), std::string::npos);
  p = {};
  p.axis.rated_current_mA = 0.0;
  EXPECT_NE(msg(p).find("axis.rated_current_mA"), std::string::npos);
  p = {};
  p.plant.m_kg = -1.0;
  EXPECT_NE(msg(p).find("plant.m"), std::string::npos);
  EXPECT_THROW(DiscreteLinearEso(1, 1e-3, -1.0, 100.0), std::invalid_argument);
}

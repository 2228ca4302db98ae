// SPDX-License-Identifier: BSD-3-Clause
// Discrete HGESO: ZOH discretisation against an independent integration, discrete pole
// placement, decay of the estimation error on a linear plant, and every rejection rule.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "ehs/rt/discrete_hgeso.hpp"

using namespace ehs;
using namespace ehs::rt;

namespace {

const model::Coefficients kNominal = model::derive_coefficients(model::PlantParams{});
constexpr double kTs = 1e-3;

/// The continuous linear part of (38): z' = A z + e3 w (w a held input), by classical RK4 with
/// n small steps over Ts. An independent check of expm.
std::array<double, 4> integrate_linear(const model::Coefficients& c, std::array<double, 4> z, double w,
                                       double Ts, int n) {
  auto f = [&](const std::array<double, 4>& x) {
    return std::array<double, 4>{
        x[1], x[2],
        -c.a1 * c.h3 * x[0] - (c.a1 + c.a2 * c.h3 + c.a3 * c.h2) * x[1] - (c.a2 + c.h3) * x[2] + x[3] + w, 0.0};
  };
  const double h = Ts / n;
  for (int k = 0; k < n; ++k) {
    const auto k1 = f(z);
    std::array<double, 4> t{};
    for (int i = 0; i < 4; ++i) t[i] = z[i] + 0.5 * h * k1[i];
    const auto k2 = f(t);
    for (int i = 0; i < 4; ++i) t[i] = z[i] + 0.5 * h * k2[i];
    const auto k3 = f(t);
    for (int i = 0; i < 4; ++i) t[i] = z[i] + h * k3[i];
    const auto k4 = f(t);
    for (int i = 0; i < 4; ++i) z[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
  }
  return z;
}

/// Time-scaled error dynamics (entries of order 1), see discrete_hgeso.cpp.
Eigen::Matrix4d scaled(const std::array<double, 16>& E, double Ts) {
  const Eigen::Vector4d s(1.0, 1.0 / Ts, 1.0 / (Ts * Ts), 1.0 / (Ts * Ts * Ts));
  Eigen::Matrix4d M;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) M(i, j) = E[static_cast<std::size_t>(4 * i + j)] * s(j) / s(i);
  return M;
}

/// Characteristic polynomial z^4 + c3 z^3 + c2 z^2 + c1 z + c0 by Faddeev-LeVerrier.
std::array<double, 4> char_poly(const Eigen::Matrix4d& A) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  std::array<double, 5> c{};
  c[4] = 1.0;
  for (int k = 1; k <= 4; ++k) {
    M = A * M + c[static_cast<std::size_t>(5 - k)] * Eigen::Matrix4d::Identity();
    c[static_cast<std::size_t>(4 - k)] = -(A * M).trace() / k;
  }
  return {c[0], c[1], c[2], c[3]};
}

}  // namespace

TEST(DiscreteHgeso, ZohMatchesIndependentIntegration) {
  const DiscreteObserverModel m = discretise_observer(kNominal, kTs);
  const std::array<double, 4> scale{1e-3, 1.0, 1e3, 1e6};  // typical z magnitudes per period
  for (int j = 0; j < 4; ++j) {
    std::array<double, 4> z0{};
    z0[static_cast<std::size_t>(j)] = scale[static_cast<std::size_t>(j)];
    const auto ref = integrate_linear(kNominal, z0, 0.0, kTs, 20000);
    for (int i = 0; i < 4; ++i) {
      const double phi_z = m.Phi[static_cast<std::size_t>(4 * i + j)] * z0[static_cast<std::size_t>(j)];
      EXPECT_NEAR(phi_z, ref[static_cast<std::size_t>(i)], 1e-9 * scale[static_cast<std::size_t>(i)] + 1e-12)
          << "Phi(" << i << "," << j << ")";
    }
  }
  const auto ref = integrate_linear(kNominal, {0, 0, 0, 0}, 1e3, kTs, 20000);
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(m.Gamma[static_cast<std::size_t>(i)] * 1e3, ref[static_cast<std::size_t>(i)],
                1e-9 * scale[static_cast<std::size_t>(i)] + 1e-12)
        << "Gamma(" << i << ")";
  }
}

TEST(DiscreteHgeso, BandwidthDesignPutsAllEigenvaluesAtExpMinusOmegaTs) {
  for (double wo : {500.0, 1000.0, 2000.0, 5000.0}) {
    DiscreteHgesoParams p;
    p.bandwidth_rad_s = wo;
    const DiscreteHgeso obs(kNominal, p, kTs);
    const double z = std::exp(-wo * kTs);
    // A 4-fold eigenvalue is too sensitive to compare eigenvalues directly: compare the
    // characteristic polynomial with (s - z)^4 instead.
    const auto c = char_poly(scaled(error_dynamics(obs.model(), obs.gains()), kTs));
    const std::array<double, 4> expected{z * z * z * z, -4.0 * z * z * z, 6.0 * z * z, -4.0 * z};
    for (int k = 0; k < 4; ++k) {
      EXPECT_NEAR(c[static_cast<std::size_t>(k)], expected[static_cast<std::size_t>(k)],
                  1e-9 * std::fabs(expected[static_cast<std::size_t>(k)]) + 1e-14)
          << "omega_o " << wo << ", coefficient of z^" << k;
    }
  }
}

TEST(DiscreteHgeso, DistinctPolesArePlacedToRelativeTolerance) {
  const DiscreteObserverModel m = discretise_observer(kNominal, kTs);
  const std::array<double, 4> poles{0.2, 0.35, 0.5, 0.8};
  const auto Lc = place_current_estimator(m, poles, kTs);
  Eigen::Vector4cd ev = scaled(error_dynamics(m, Lc), kTs).eigenvalues();
  std::array<double, 4> re{};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(ev[i].imag(), 0.0, 1e-9);
    re[static_cast<std::size_t>(i)] = ev[i].real();
  }
  std::sort(re.begin(), re.end());
  for (std::size_t i = 0; i < 4; ++i) EXPECT_NEAR(re[i], poles[i], 1e-9 * poles[i]);
}

// A plant that is exactly the observer's linear model (u = 0, constant disturbance z4), simulated
// by an independent integrator: the corrected-estimate error must follow e_k = ((I - Lc C) Phi)^k e_0.
TEST(DiscreteHgeso, ErrorDecaysAsTheDesignedErrorDynamics) {
  DiscreteHgesoParams p;
  p.bandwidth_rad_s = 1500.0;
  DiscreteHgeso obs(kNominal, p, kTs);
  std::array<double, 4> z{0.01, 0.05, 0.0, 2.0e4};  // true state; z4 = d constant
  // Start the observer at the first sample as the controller does: (y0, 0, 0, 0) ...
  obs.initialise(z[0]);
  Eigen::Vector4d e(obs.state()[0] - z[0], obs.state()[1] - z[1], obs.state()[2] - z[2], obs.state()[3] - z[3]);
  Eigen::Matrix4d E;
  const auto Ea = error_dynamics(obs.model(), obs.gains());
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) E(i, j) = Ea[static_cast<std::size_t>(4 * i + j)];
  const std::array<double, 4> scale{1e-6, 1e-3, 1.0, 1e3};
  double first_err = 0.0, last_err = 0.0;
  for (int k = 1; k <= 40; ++k) {
    z = integrate_linear(kNominal, z, 0.0, kTs, 200);
    obs.update(z[0], 0.0);
    e = E * e;
    for (int i = 0; i < 4; ++i) {
      const double err = obs.state()[static_cast<std::size_t>(i)] - z[static_cast<std::size_t>(i)];
      EXPECT_NEAR(err, e(i), 1e-6 * scale[static_cast<std::size_t>(i)] + 1e-7 * std::fabs(e(i)))
          << "k = " << k << ", state " << i;
    }
    const double rel = std::fabs(obs.state()[3] - z[3]) / 2.0e4;
    if (k == 5) first_err = rel;
    last_err = rel;
  }
  // Four eigenvalues at exp(-1.5) ~ 0.22: after 40 samples the estimate has converged.
  EXPECT_GT(first_err, 1e-3);
  EXPECT_LT(last_err, 1e-6);
}

TEST(DiscreteHgeso, InitialiseStartsAtFirstSample) {
  DiscreteHgeso obs(kNominal, DiscreteHgesoParams{}, kTs);
  obs.initialise(0.0123);
  EXPECT_EQ(obs.state()[0], 0.0123);
  EXPECT_EQ(obs.state()[1], 0.0);
  EXPECT_EQ(obs.state()[2], 0.0);
  EXPECT_EQ(obs.state()[3], 0.0);
}

TEST(DiscreteHgeso, GivenStableGainsAreUsedAsGiven) {
  DiscreteHgeso designed(kNominal, DiscreteHgesoParams{}, kTs);
  DiscreteHgesoParams p;
  p.gains = designed.gains();
  EXPECT_TRUE(p.gains_given());
  EXPECT_EQ(p.validate(kNominal, kTs), "");
  DiscreteHgeso given(kNominal, p, kTs);
  EXPECT_EQ(given.gains(), designed.gains());
}

TEST(DiscreteHgeso, RejectsUnstableGainsNamingEigenvalueAndMagnitude) {
  DiscreteHgesoParams p;
  p.gains = {0.0, 0.0, 0.0, 0.0};  // no correction: the z4 integrator stays at 1
  const std::string err = p.validate(kNominal, kTs);
  EXPECT_NE(err.find("observer.gains: the discrete error dynamics (I - Lc C) Phi are not stable"),
            std::string::npos)
      << err;
  EXPECT_NE(err.find("has magnitude 1 >= 1"), std::string::npos) << err;
  p.gains = {2.5, 0.0, 0.0, 0.0};  // over-correction of z1 alone
  const std::string err2 = p.validate(kNominal, kTs);
  EXPECT_NE(err2.find("eigenvalue"), std::string::npos) << err2;
  EXPECT_NE(err2.find(">= 1"), std::string::npos) << err2;
  try {
    DiscreteHgeso obs(kNominal, p, kTs);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), err2);
  }
}

TEST(DiscreteHgeso, RejectsBadSettings) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  DiscreteHgesoParams p;
  EXPECT_EQ(p.validate(kNominal, kTs), "");
  EXPECT_EQ(p.validate(kNominal, 0.0), "axis.sample_time_s: must be finite and > 0");
  EXPECT_EQ(p.validate(kNominal, nan), "axis.sample_time_s: must be finite and > 0");
  p = DiscreteHgesoParams{};
  p.bandwidth_rad_s = -1.0;
  EXPECT_EQ(p.validate(kNominal, kTs), "observer.bandwidth_rad_s: must be finite and > 0");
  p.bandwidth_rad_s = std::numeric_limits<double>::infinity();
  EXPECT_EQ(p.validate(kNominal, kTs), "observer.bandwidth_rad_s: must be finite and > 0");
  p = DiscreteHgesoParams{};
  p.gains = {1.0, 2.0, nan, 4.0};
  EXPECT_EQ(p.validate(kNominal, kTs), "observer.gains: give all four current-estimator gains Lc1..Lc4 (finite) or none");
  EXPECT_THROW(DiscreteHgeso(kNominal, p, kTs), std::invalid_argument);
  try {
    DiscreteHgeso obs(kNominal, DiscreteHgesoParams{}, kTs, -0.5);
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), "observer lead_samples: must be finite and >= 0");
  }
}

// predict_ahead(u) over lead Ts equals the ZOH model at lead Ts, and does not change the state.
TEST(DiscreteHgeso, PredictAheadUsesTheLeadHorizon) {
  DiscreteHgeso obs(kNominal, DiscreteHgesoParams{}, kTs, 0.5);
  obs.initialise(0.01);
  obs.update(0.0101, 5.0);
  const auto z = obs.state();
  const auto ahead = obs.predict_ahead(5.0);
  const DiscreteObserverModel half = discretise_observer(kNominal, 0.5 * kTs);
  const double bu = model::beta(kNominal, z[0], z[1], z[2], 1.0) * 5.0;
  for (std::size_t i = 0; i < 4; ++i) {
    double expected = half.Gamma[i] * bu;
    for (std::size_t j = 0; j < 4; ++j) expected += half.Phi[4 * i + j] * z[j];
    EXPECT_NEAR(ahead[i], expected, 1e-12 * (std::fabs(expected) + 1.0));
  }
  EXPECT_EQ(obs.state(), z);
  DiscreteHgeso no_lead(kNominal, DiscreteHgesoParams{}, kTs);
  no_lead.initialise(0.02);
  EXPECT_EQ(no_lead.predict_ahead(10.0), no_lead.state());
}

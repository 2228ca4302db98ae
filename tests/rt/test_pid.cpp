// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "ehs/rt/pid.hpp"

using namespace ehs::rt;

namespace {

constexpr double kTs = 1e-3, kLimit = 100.0;  // the axis's Ts and rated current in these tests

PidParams hand_params() {
  PidParams p;
  p.kp = 2.0;
  p.ki = 10.0;
  p.kd = 0.5;
  p.derivative_filter_s = 0.01;
  p.anti_windup = AntiWindup::BackCalculation;
  p.tracking_time_s = 0.05;
  return p;
}

std::string ctor_message(const PidParams& p) {
  try {
    DiscretePid pid(p, kTs, kLimit);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "no throw";
}

}  // namespace

// First samples computed by hand: r = 1 (a step at k = 0), y = 0, 0.1, 0.3.
TEST(Pid, HandComputedStep) {
  DiscretePid pid(hand_params(), kTs, kLimit);
  // k = 0: no derivative kick at start-up, I_0 = 0.
  PidTerms t = pid.update(1.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(t.p, 2.0);
  EXPECT_DOUBLE_EQ(t.i, 0.0);
  EXPECT_DOUBLE_EQ(t.d, 0.0);
  EXPECT_DOUBLE_EQ(t.u, 2.0);
  EXPECT_DOUBLE_EQ(pid.integral(), 0.01);  // I_1 = ki Ts e_0
  // k = 1: D_1 = -kd/(Tf+Ts) (0.1 - 0) = -4.5454..
  t = pid.update(1.0, 0.0, 0.1);
  const double D1 = -0.5 / 0.011 * 0.1;
  EXPECT_NEAR(t.d, D1, 1e-12);
  EXPECT_NEAR(t.p, 1.8, 1e-15);
  EXPECT_NEAR(t.i, 0.01, 1e-15);
  EXPECT_NEAR(t.u, 1.8 + 0.01 + D1, 1e-12);
  EXPECT_NEAR(pid.integral(), 0.019, 1e-15);
  // k = 2: D_2 = Tf/(Tf+Ts) D_1 - kd/(Tf+Ts) (0.3 - 0.1)
  t = pid.update(1.0, 0.0, 0.3);
  const double D2 = 0.01 / 0.011 * D1 - 0.5 / 0.011 * 0.2;
  EXPECT_NEAR(t.d, D2, 1e-12);
  EXPECT_NEAR(t.u, 1.4 + 0.019 + D2, 1e-12);
  EXPECT_FALSE(t.clipped);
  // The feedforward term is kff r'.
  PidParams p = hand_params();
  p.velocity_feedforward = 3.0;
  DiscretePid ff(p, kTs, kLimit);
  EXPECT_DOUBLE_EQ(ff.update(0.0, 0.5, 0.0).u, 1.5);
}

// Anti-windup, by hand: limits +-1, kp = 2, ki = 10, Tt = 0.05, r = 1, y = 0 (v = 2 > 1).
TEST(Pid, AntiWindupByHand) {
  PidParams p = hand_params();
  p.kd = 0.0;
  DiscretePid bc(p, kTs, 1.0);  // limits +-1
  PidTerms t = bc.update(1.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(t.u, 1.0);
  EXPECT_TRUE(t.clipped);
  EXPECT_NEAR(bc.integral(), 0.01 + 0.02 * (1.0 - 2.0), 1e-15);  // -0.01
  t = bc.update(1.0, 0.0, 0.0);
  EXPECT_NEAR(t.v, 1.99, 1e-15);
  EXPECT_NEAR(bc.integral(), -0.01 + 0.01 + 0.02 * (1.0 - 1.99), 1e-15);
  // Fixed point of back-calculation: ki e Ts = (Ts/Tt)(v - u) -> v = u + ki e Tt = 1.5, I = -0.5.
  for (int k = 0; k < 5000; ++k) t = bc.update(1.0, 0.0, 0.0);
  EXPECT_NEAR(bc.integral(), -0.5, 1e-9);
  // When the error vanishes the output leaves the limit at once.
  EXPECT_FALSE(bc.update(0.0, 0.0, 0.0).clipped);

  p.anti_windup = AntiWindup::ConditionalIntegration;
  DiscretePid ci(p, kTs, 1.0);
  for (int k = 0; k < 5000; ++k) (void)ci.update(1.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(ci.integral(), 0.0);  // never integrates into the limit
  // Clipped high (by a large feedforward) while e < 0: integrating moves out of the limit.
  p.velocity_feedforward = 1.0;
  DiscretePid ci2(p, kTs, 1.0);
  EXPECT_TRUE(ci2.update(-0.1, 5.0, 0.0).clipped);
  EXPECT_DOUBLE_EQ(ci2.integral(), -0.001);

  p.anti_windup = AntiWindup::None;
  DiscretePid none(p, kTs, 1.0);
  for (int k = 0; k < 5000; ++k) (void)none.update(1.0, 0.0, 0.0);
  EXPECT_NEAR(none.integral(), 50.0, 1e-9);  // wound up: ki Ts e per sample
  EXPECT_TRUE(none.update(0.0, 0.0, 0.0).clipped);
}

// Closed loop with a known answer: PI on the first-order plant y' = -a y + b u, exact ZOH.
// With Ti = kp/ki = 1/a the zero cancels the plant pole; the loop is first order with time
// constant 1/(kp b) and no steady-state error.
TEST(Pid, PiOnFirstOrderPlantHasDesignedTimeConstantAndNoOffset) {
  const double a = 2.0, b = 1.0, kp = 10.0, ki = kp * a, Ts = 1e-3;
  PidParams p;
  p.kp = kp;
  p.ki = ki;
  p.kd = 0.0;
  DiscretePid pid(p, Ts, 1e6);
  const double ad = std::exp(-a * Ts), bd = (1.0 - ad) * b / a;
  double y = 0.0, t63 = -1.0;
  const double tau = 1.0 / (kp * b);
  for (int k = 0; k < 20000; ++k) {
    const double u = pid.update(1.0, 0.0, y).u;
    y = ad * y + bd * u;
    const double t = (k + 1) * Ts;
    if (t63 < 0.0 && y >= 1.0 - std::exp(-1.0)) t63 = t;
    if (std::fabs(t - tau) < 0.5 * Ts) {
      EXPECT_NEAR(y, 1.0 - std::exp(-1.0), 0.01);
    }
  }
  EXPECT_NEAR(t63, tau, 0.02 * tau);
  EXPECT_NEAR(y, 1.0, 1e-9);
}

TEST(Pid, ValidateNamesFieldAndRule) {
  EXPECT_EQ(PidParams{}.validate(), "");
  PidParams p;
  EXPECT_THROW(DiscretePid(p, 0.0, 50.0), std::invalid_argument);   // Ts is the axis's
  EXPECT_THROW(DiscretePid(p, 1e-3, 0.0), std::invalid_argument);   // so is the output limit
  p = PidParams{};
  p.kp = -1.0;
  EXPECT_NE(ctor_message(p).find("kp"), std::string::npos);
  p = PidParams{};
  p.ki = NAN;
  EXPECT_NE(ctor_message(p).find("ki"), std::string::npos);
  p = PidParams{};
  p.kd = -1.0;
  EXPECT_NE(ctor_message(p).find("kd"), std::string::npos);
  p = PidParams{};
  p.derivative_filter_s = -1.0;
  EXPECT_NE(ctor_message(p).find("derivative_filter_s"), std::string::npos);
  p = PidParams{};
  p.velocity_feedforward = INFINITY;
  EXPECT_NE(ctor_message(p).find("velocity_feedforward"), std::string::npos);
  p = PidParams{};
  p = PidParams{};
  p.tracking_time_s = 0.0;
  EXPECT_NE(ctor_message(p).find("tracking_time_s"), std::string::npos);
  p.anti_windup = AntiWindup::ConditionalIntegration;  // Tt unused then, but a described field has one rule
  EXPECT_NE(p.validate().find("tracking_time_s: must be finite and > 0 (got 0)"), std::string::npos);

  PidControllerParams cp;
  cp.axis.stroke_m = -1.0;
  EXPECT_NE(cp.validate().find("axis.stroke_m"), std::string::npos);
  EXPECT_THROW(PidController{cp}, std::invalid_argument);
}

// The PID as an AxisController: its output limit is the rated current, Saturated status.
TEST(Pid, AxisControllerSaturatesAtTheRatedCurrent) {
  PidControllerParams cp;
  cp.reference.kind = ReferenceKind::Sine;
  cp.reference.amplitude_m = 0.0;
  cp.reference.offset_m = 0.01;
  cp.pid.kp = 1e4;  // 0.01 m error -> 100 mA
  cp.axis.rated_current_mA = 20.0;
  PidController c(cp);
  AxisOutput out;
  EXPECT_EQ(c.step({0.0, 0.0}, out), Status::Saturated);
  EXPECT_DOUBLE_EQ(out.current_mA, 20.0);
  EXPECT_DOUBLE_EQ(out.reference_m, 0.01);
  EXPECT_EQ(c.step({1e-3, 0.01}, out), Status::Ok);
}

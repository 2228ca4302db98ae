// SPDX-License-Identifier: BSD-3-Clause
// The P + velocity-feedforward baseline (p_velocity_ff.hpp): its current is the commanded
// velocity over the flow gain of Table I's valve and cylinder, computed here independently.
#include <gtest/gtest.h>

#include <cmath>

#include "ehs/rt/p_velocity_ff.hpp"

namespace {

using namespace ehs::rt;

double no_load_gain_m_s_per_mA(const ehs::model::PlantParams& p) {
  // Q = Cd w kv u sqrt(Ps / rho) (no load), velocity = Q / Ap.
  return p.Cd * p.w_m * p.kv_m_per_mA * std::sqrt(p.Ps_Pa / p.rho_kg_per_m3) / p.Ap_m2;
}

TEST(PVelocityFf, CurrentIsCommandedVelocityOverFlowGain) {
  PVelocityFfControllerParams p;
  p.reference.amplitude_m = 0.02;
  p.reference.frequency_Hz = 0.5;  // r = 0.02 sin(pi t): r(0) = 0, r'(0) = 0.02 pi
  PVelocityFfController c(p);
  AxisInput in;
  in.position_m = -0.001;
  AxisOutput out;
  ASSERT_EQ(c.step(in, out), Status::Ok);
  const double v_cmd = p.law.kp_1_s * 0.001 + p.law.velocity_feedforward * 0.02 * M_PI;
  const double kv = no_load_gain_m_s_per_mA(p.plant);
  EXPECT_NEAR(kv, 0.0103, 1e-4);  // ~ 97 mA per m/s
  EXPECT_NEAR(out.current_mA, v_cmd / kv, 1e-9 * std::fabs(v_cmd / kv));
  EXPECT_DOUBLE_EQ(out.diagnostics[0], v_cmd);
  EXPECT_NEAR(out.diagnostics[1], kv, 1e-12);
  ASSERT_EQ(c.diagnostics().size(), 2u);
  EXPECT_EQ(c.diagnostics()[0].name, "v_cmd");
}

// The acceleration feedforward adds kaff r'' to the commanded velocity: on r = A sin(w t + phi)
// at t = 0, r'' = -A w^2 sin(phi).
TEST(PVelocityFf, AccelerationFeedforwardAddsTheReferenceAcceleration) {
  PVelocityFfControllerParams p;
  p.reference.amplitude_m = 0.02;
  p.reference.frequency_Hz = 0.5;
  p.reference.phase_rad = 0.5 * M_PI;  // r(0) = A, r'(0) = 0, r''(0) = -A w^2
  p.law.acceleration_feedforward_s = 0.01;
  PVelocityFfController c(p);
  AxisInput in;
  in.position_m = 0.02;
  AxisOutput out;
  ASSERT_EQ(c.step(in, out), Status::Ok);
  const double w = M_PI;
  const double v_cmd = p.law.acceleration_feedforward_s * (-0.02 * w * w);
  EXPECT_NEAR(out.diagnostics[0], v_cmd, 1e-12);
  EXPECT_NEAR(out.current_mA, v_cmd / no_load_gain_m_s_per_mA(p.plant), 1e-9);
  // Its rule: in [0, 1] s.
  p.law.acceleration_feedforward_s = -0.01;
  EXPECT_NE(p.validate().find("p_vff.acceleration_feedforward_s"), std::string::npos) << p.validate();
}

TEST(PVelocityFf, FlowGainAtLoadAndSaturation) {
  PVelocityFfControllerParams p;
  p.law.flow_gain_at_load = true;
  PVelocityFfController c(p);
  AxisInput in;
  in.position_m = -0.0005;                     // r(0) = 0: a positive command
  in.load_pressure_Pa = 0.75 * p.plant.Ps_Pa;  // opposing it: half the no-load flow gain
  AxisOutput out;
  ASSERT_EQ(c.step(in, out), Status::Ok);
  const double v_cmd = out.diagnostics[0];
  ASSERT_GT(v_cmd, 0.0);
  EXPECT_NEAR(out.diagnostics[1], 0.5 * no_load_gain_m_s_per_mA(p.plant), 1e-12);
  EXPECT_NEAR(out.current_mA, v_cmd / out.diagnostics[1], 1e-9);
  in.time_s = 1e-3;
  in.position_m = -0.03;  // far behind: clipped at the rated current
  EXPECT_EQ(c.step(in, out), Status::Saturated);
  EXPECT_EQ(out.current_mA, p.axis.rated_current_mA);
  PVelocityFfControllerParams bad;
  bad.law.kp_1_s = 0.0;
  EXPECT_THROW(PVelocityFfController{bad}, std::invalid_argument);
  EXPECT_NE(bad.validate().find("p_vff.kp_1_s"), std::string::npos);
}

}  // namespace

// SPDX-License-Identifier: BSD-3-Clause
// controller.input_gain_factor as its own field of the proposed controller's parameters (C ABI 1.5:
// ehs_rt_params.input_gain_factor): the controller's model of the valve gain is factor x kv, the
// rule [0.1, 10] is enforced at every door that creates one, and a client of an older layout
// (struct_size without the field) gets the default 1.
#include <gtest/gtest.h>

#include <cmath>
#include <cstddef>
#include <string>
#include <vector>

#include "ehs/rt/ehs_rt.h"
#include "ehs/rt/hgeso_controller.hpp"

using namespace ehs::rt;

namespace {
std::vector<double> currents(AxisController& c) {
  std::vector<double> u;
  for (int k = 1; k <= 200; ++k) {
    AxisInput in;
    in.time_s = k * 1e-3;
    in.position_m = 1e-3 * std::sin(0.01 * k);
    AxisOutput out;
    (void)c.step(in, out);
    u.push_back(out.current_mA);
  }
  return u;
}
}  // namespace

TEST(InputGainFactor, IsTheModelsValveGainFactor) {
  HgesoControllerParams a;
  a.input_gain_factor = 2.5;
  HgesoControllerParams b;
  b.plant.kv_m_per_mA = a.plant.kv_m_per_mA * 2.5;  // what ehs export used to fold in
  EXPECT_EQ(a.model_plant().kv_m_per_mA, b.plant.kv_m_per_mA);
  EXPECT_EQ(a.plant.kv_m_per_mA, HgesoControllerParams{}.plant.kv_m_per_mA);  // the plant's own kv is kept
  HgesoBacksteppingController ca(a), cb(b);
  EXPECT_EQ(currents(ca), currents(cb));
  HgesoControllerParams one;
  HgesoBacksteppingController c1(one);
  EXPECT_NE(currents(c1), currents(ca));
}

TEST(InputGainFactor, RuleAtTheCppAndTheCDoor) {
  HgesoControllerParams p;
  p.input_gain_factor = 20.0;
  EXPECT_NE(p.validate().find("input_gain_factor"), std::string::npos) << p.validate();
  EXPECT_NE(p.validate().find("[0.1, 10]"), std::string::npos) << p.validate();
  ehs_rt_params c;
  ehs_rt_default_params(&c);
  EXPECT_EQ(c.input_gain_factor, 1.0);
  c.input_gain_factor = 0.05;
  char err[256];
  ehs_rt_controller* h = nullptr;
  ASSERT_EQ(ehs_rt_create(&c, &h, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_EQ(h, nullptr);
  EXPECT_NE(std::string(err).find("input_gain_factor"), std::string::npos) << err;
}

TEST(InputGainFactor, OlderClientGetsTheDefault) {
  ehs_rt_params c;
  ehs_rt_default_params(&c);
  c.input_gain_factor = 5.0;                                    // beyond an older client's struct
  c.struct_size = offsetof(ehs_rt_params, input_gain_factor);  // the 1.3 layout
  char err[256];
  ehs_rt_controller* h = nullptr;
  ASSERT_EQ(ehs_rt_create(&c, &h, err, sizeof err), EHS_RT_OK) << err;
  ehs_rt_params full;
  ehs_rt_default_params(&full);
  ehs_rt_controller* g = nullptr;
  ASSERT_EQ(ehs_rt_create(&full, &g, err, sizeof err), EHS_RT_OK) << err;
  for (int k = 1; k <= 100; ++k) {
    ehs_rt_input in;
    ehs_rt_default_input(&in);
    in.time_s = k * 1e-3;
    in.position_m = 1e-4 * k;
    ehs_rt_output a, b;
    a.struct_size = b.struct_size = sizeof a;
    ehs_rt_step(h, &in, &a);
    ehs_rt_step(g, &in, &b);
    ASSERT_EQ(a.current_mA, b.current_mA) << k;
  }
  ehs_rt_destroy(h);
  ehs_rt_destroy(g);
}

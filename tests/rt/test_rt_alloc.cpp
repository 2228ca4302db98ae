// SPDX-License-Identifier: BSD-3-Clause
// No heap allocation while stepping, counted by tests/support/limit_malloc.hpp inside the loops.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>

#include "support/limit_malloc.hpp"
#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"



using namespace ehs;
using namespace ehs::rt;

TEST(RtAlloc, NoHeapAllocationOver100000ClosedLoopSteps) {
  HgesoControllerParams p;
  p.reference.frequency_Hz = 2.0;
  HgesoBacksteppingController ctl(p);
  // Plant stand-in: the nominal linear model, exactly discretised, driven by the applied current.
  const model::Coefficients c = model::derive_coefficients(p.plant);
  const DiscreteObserverModel m = discretise_observer(c, p.axis.sample_time_s);
  const double b = model::beta(c, 0.0, 0.0, 0.0, 1.0);
  double z[4] = {0, 0, 0, 0};
  AxisOutput out;
  long faults = 0;
  double checksum = 0.0;

  ehs::test::CountAllocations counter;
  for (int k = 0; k < 100000; ++k) {
    AxisInput in;
    in.time_s = k * p.axis.sample_time_s;
    // Every 10 000th sample is bad, so that the fault path is exercised too.
    in.position_m = (k % 10000 == 5000) ? std::numeric_limits<double>::quiet_NaN() : z[0];
    if (is_error(ctl.step(in, out))) ++faults;
    double n[4];
    for (int i = 0; i < 4; ++i) {
      n[i] = m.Gamma[static_cast<std::size_t>(i)] * b * out.current_mA;
      for (int j = 0; j < 4; ++j) n[i] += m.Phi[static_cast<std::size_t>(4 * i + j)] * z[j];
    }
    for (int i = 0; i < 4; ++i) z[i] = n[i];
    checksum += out.current_mA;
  }
  ctl.reset();
  counter.stop();

  EXPECT_EQ(counter.count(), 0);
  EXPECT_EQ(faults, 10);
  EXPECT_TRUE(std::isfinite(checksum));
  EXPECT_LT(std::fabs(z[0]), 0.03);  // it tracked a 20 mm sine, not diverged
}

// Every controller of the core (one frame, four laws): 20 000 steps each on a measured sine,
// with rejected samples of every kind, a streamed setpoint, late samples, disable/enable and a
// reset in the middle; not one allocation.
TEST(RtAlloc, NoHeapAllocationForEveryController) {
  ConventionalBacksteppingParams bo;
  bo.pressure_source = PressureSource::Observer;
  LadrcControllerParams l3;
  l3.ladrc.order = 3;
  HgesoBacksteppingController proposed{HgesoControllerParams{}};
  ConventionalBackstepping bs{ConventionalBacksteppingParams{}};
  ConventionalBackstepping bsobs{bo};
  PidController pid{PidControllerParams{}};
  LadrcController ladrc{LadrcControllerParams{}};
  LadrcController ladrc3{l3};
  AxisController* all[] = {&proposed, &bs, &bsobs, &pid, &ladrc, &ladrc3};
  double checksum = 0.0;
  ehs::test::CountAllocations counter;
  for (AxisController* c : all) {
    AxisOutput out;
    for (int k = 0; k < 20000; ++k) {
      AxisInput in;
      in.time_s = k * 1e-3;
      in.position_m = 0.01 * std::sin(3.0 * in.time_s);
      in.load_pressure_Pa = 1e6;
      if (k % 1000 == 100) in.position_m = std::numeric_limits<double>::quiet_NaN();
      if (k % 1000 == 200) in.position_m = 1.0;  // out of stroke
      if (k % 1000 == 300) in.time_s = 0.0;      // not advancing
      if (k % 1000 == 400) in.load_pressure_Pa = std::numeric_limits<double>::infinity();
      if (k == 10000) c->reset();
      if (k >= 5000 && k < 15000) in.setpoint_m = 0.005;  // streamed, through the shaper
      if (k % 1000 == 600) in.time_s += 3e-3;              // a late sample
      in.enabled = (k % 3000) < 2800;                      // disable / bumpless enable

      c->step(in, out);
      checksum += out.current_mA + out.diagnostics[0];
    }
  }
  counter.stop();
  EXPECT_EQ(counter.count(), 0);
  EXPECT_TRUE(std::isfinite(checksum));
}

// The counter itself works (otherwise the test above proves nothing).
TEST(RtAlloc, CounterSeesAllocations) {
  ehs::test::CountAllocations counter;
  void* v = ::operator new(64);  // a direct call cannot be elided like a new-expression
  counter.stop();
  ::operator delete(v);
  EXPECT_GE(counter.count(), 1);
}

// SPDX-License-Identifier: BSD-3-Clause
// The fault policy of axis_controller.hpp: SampleGuard on its own (exact, hand-computed values).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/sample_guard.hpp"

using namespace ehs::rt;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

SampleGuardParams guard_params() {
  SampleGuardParams p;
  p.sample_time_s = 1e-3;
  p.stroke_m = 0.043;
  p.rated_current_mA = 50.0;
  p.fault_decay_s = 0.01;
  p.reinit_after_faults = 3;
  return p;
}

AxisInput sample(double t, double y) {
  AxisInput in;
  in.time_s = t;
  in.position_m = y;
  return in;
}

}  // namespace

TEST(SampleGuard, ParamsValidateNamesFieldAndRule) {
  EXPECT_EQ(guard_params().validate(), "");
  auto expect = [](auto mutate, const std::string& msg) {
    SampleGuardParams p = guard_params();
    mutate(p);
    EXPECT_EQ(p.validate("axis."), msg);
  };
  expect([](SampleGuardParams& p) { p.sample_time_s = 0.0; }, "axis.sample_time_s: must be in [1e-06, 1] (<= sim.duration_s) (got 0)");
  expect([](SampleGuardParams& p) { p.sample_time_s = kNaN; }, "axis.sample_time_s: must be in [1e-06, 1] (<= sim.duration_s) (got nan)");
  expect([](SampleGuardParams& p) { p.stroke_m = -1.0; }, "axis.stroke_m: must be finite and > 0 (got -1)");
  expect([](SampleGuardParams& p) { p.stroke_m = kInf; }, "axis.stroke_m: must be finite and > 0 (got inf)");
  expect([](SampleGuardParams& p) { p.rated_current_mA = 0.0; }, "axis.rated_current_mA: must be finite and > 0 (got 0)");
  expect([](SampleGuardParams& p) { p.fault_decay_s = -0.1; }, "axis.fault_decay_s: must be finite and > 0 (got -0.1)");
  expect([](SampleGuardParams& p) { p.reinit_after_faults = -1; }, "axis.reinit_after_faults: must be >= 0 (got -1)");
}

TEST(SampleGuard, ClassifiesBadSamplesInDocumentedOrder) {
  SampleGuard g(guard_params());
  EXPECT_TRUE(g.first_sample());
  EXPECT_EQ(g.check(sample(0.0, 0.0)), Status::Ok);
  g.accept(1.0);
  EXPECT_FALSE(g.first_sample());
  EXPECT_EQ(g.check(sample(0.001, kNaN)), Status::NonFinitePosition);
  EXPECT_EQ(g.check(sample(0.001, kInf)), Status::NonFinitePosition);
  EXPECT_EQ(g.check(sample(0.001, -kInf)), Status::NonFinitePosition);
  EXPECT_EQ(g.check(sample(0.001, 0.0431)), Status::OutOfStroke);
  EXPECT_EQ(g.check(sample(0.001, -0.05)), Status::OutOfStroke);
  EXPECT_EQ(g.check(sample(0.0, 0.0)), Status::TimeNotAdvancing);     // repeated
  EXPECT_EQ(g.check(sample(-0.001, 0.0)), Status::TimeNotAdvancing);  // decreasing
  EXPECT_EQ(g.check(sample(kNaN, 0.0)), Status::TimeNotAdvancing);
  // Position is checked before time.
  EXPECT_EQ(g.check(sample(0.0, kNaN)), Status::NonFinitePosition);
  EXPECT_EQ(g.consecutive_faults(), 9);
  // Exactly at the stroke is accepted.
  EXPECT_EQ(g.check(sample(0.001, 0.043)), Status::Recovered);
  EXPECT_TRUE(g.needs_reinit());  // 9 > 3 consecutive faults
  g.accept(2.0);
  EXPECT_FALSE(g.needs_reinit());
  EXPECT_EQ(g.check(sample(0.002, -0.043)), Status::Ok);
}

TEST(SampleGuard, PressureCheckedOnlyWhenUsed) {
  AxisInput in = sample(0.0, 0.0);
  in.load_pressure_Pa = kInf;
  SampleGuard unused(guard_params());
  EXPECT_EQ(unused.check(in), Status::Ok);
  SampleGuard used(guard_params(), /*pressure_used=*/true);
  EXPECT_EQ(used.check(in), Status::NonFinitePressure);
  in.load_pressure_Pa = 1e6;
  EXPECT_EQ(used.check(in), Status::Recovered);
}

TEST(SampleGuard, HoldsThenDecaysExponentially) {
  const SampleGuardParams p = guard_params();
  SampleGuard g(p);
  ASSERT_EQ(g.check(sample(0.0, 0.0)), Status::Ok);
  g.accept(30.0);
  for (int n = 1; n <= 50; ++n) {
    ASSERT_EQ(g.check(sample(0.001 * n, kNaN)), Status::NonFinitePosition);
    const double i = g.safe_output();
    const double expected = 30.0 * std::exp(-(n - 1) * p.sample_time_s / p.fault_decay_s);
    EXPECT_NEAR(i, expected, 1e-12) << "rejected sample " << n;
    EXPECT_DOUBLE_EQ(g.applied_current_mA(), i);
  }
  EXPECT_LT(g.applied_current_mA(), 30.0 * std::exp(-4.8));
  // The last good current is still the one before the fault.
  EXPECT_DOUBLE_EQ(g.last_good_current_mA(), 30.0);
}

TEST(SampleGuard, SafeOutputBeforeAnyGoodSampleIsZero) {
  SampleGuard g(guard_params());
  EXPECT_EQ(g.check(sample(0.0, kNaN)), Status::NonFinitePosition);
  EXPECT_EQ(g.safe_output(), 0.0);
  EXPECT_TRUE(g.first_sample());
  EXPECT_EQ(g.check(sample(0.001, 0.01)), Status::Recovered);
  EXPECT_TRUE(g.first_sample());
}

TEST(SampleGuard, ReinitOnlyAfterMoreThanTheConfiguredFaults) {
  SampleGuard g(guard_params());  // reinit_after_faults = 3
  ASSERT_EQ(g.check(sample(0.0, 0.0)), Status::Ok);
  g.accept(0.0);
  double t = 0.0;
  for (int k = 0; k < 3; ++k) EXPECT_EQ(g.check(sample(t += 1e-3, kNaN)), Status::NonFinitePosition);
  EXPECT_EQ(g.check(sample(t += 1e-3, 0.0)), Status::Recovered);
  EXPECT_FALSE(g.needs_reinit());  // exactly 3: not more than 3
  g.accept(0.0);
  for (int k = 0; k < 4; ++k) EXPECT_EQ(g.check(sample(t += 1e-3, kNaN)), Status::NonFinitePosition);
  EXPECT_EQ(g.check(sample(t += 1e-3, 0.0)), Status::Recovered);
  EXPECT_TRUE(g.needs_reinit());
}

TEST(SampleGuard, RejectedTimeStampIsNotRecorded) {
  SampleGuard g(guard_params());
  ASSERT_EQ(g.check(sample(1.0, 0.0)), Status::Ok);
  g.accept(0.0);
  EXPECT_DOUBLE_EQ(g.last_interval_s(), 0.0);
  EXPECT_EQ(g.check(sample(1.002, kNaN)), Status::NonFinitePosition);  // t = 1.002 rejected
  EXPECT_EQ(g.check(sample(1.0015, 0.0)), Status::Recovered);           // 1.0015 > 1.0 is fine
  EXPECT_DOUBLE_EQ(g.last_time_s(), 1.0015);
  EXPECT_NEAR(g.last_interval_s(), 0.0015, 1e-15);
}

// One glitch of the host's clock costs one sample: a forward jump beyond 10.5 periods is rejected
// as TimeJump, its time stamp is not recorded, and the next normal sample is accepted.
TEST(SampleGuard, ForwardTimeJumpIsRejectedWithoutLockingOut) {
  SampleGuard g(guard_params());
  ASSERT_EQ(g.check(sample(0.0, 0.0)), Status::Ok);
  g.accept(5.0);
  EXPECT_EQ(g.check(sample(1e9, 0.0)), Status::TimeJump);
  EXPECT_EQ(g.check(sample(1e300, 0.0)), Status::TimeJump);
  EXPECT_EQ(g.check(sample(0.0 + 11e-3, 0.0)), Status::TimeJump);  // 11 periods: beyond 10.5
  EXPECT_EQ(g.check(sample(4e-3, 0.0)), Status::Recovered);         // the next normal sample
  EXPECT_FALSE(g.needs_reinit());                                   // 3 faults: not more than 3
  g.accept(5.0);
  EXPECT_EQ(g.check(sample(5e-3, 0.0)), Status::Ok);
  g.accept(5.0);
  EXPECT_EQ(g.check(sample(15e-3, 0.0)), Status::LateSample);  // 10 periods: still accepted
  g.accept(5.0);
  EXPECT_EQ(g.check(sample(15.4e-3, 0.0)), Status::EarlySample);
  g.accept(5.0);
  EXPECT_EQ(g.check(sample(16.4e-3, 0.0)), Status::Ok);
  EXPECT_EQ(status_name(Status::TimeJump), std::string("time_jump"));
}

// A clock that moved for good (reset to 0, or jumped and stays there) is adopted after more than
// reinit_after_faults consecutive time rejections: the axis restarts, it is not locked out.
TEST(SampleGuard, MovedTimeBaseIsAdoptedAfterTheReinitCount) {
  for (double offset : {-10.0, 1e9}) {
    SampleGuard g(guard_params());  // reinit_after_faults = 3
    ASSERT_EQ(g.check(sample(5.0, 0.0)), Status::Ok);
    g.accept(1.0);
    double t = 5.0 + offset;
    const Status expected = offset < 0 ? Status::TimeNotAdvancing : Status::TimeJump;
    for (int k = 0; k < 4; ++k) EXPECT_EQ(g.check(sample(t += 1e-3, 0.0)), expected);
    EXPECT_EQ(g.check(sample(t += 1e-3, 0.0)), Status::Recovered);
    EXPECT_TRUE(g.needs_reinit());  // restarts as at start-up
    g.accept(1.0);
    EXPECT_EQ(g.check(sample(t += 1e-3, 0.0)), Status::Ok);
  }
}

TEST(SampleGuard, SaturatesAtRatedCurrent) {
  SampleGuard g(guard_params());
  double i = 49.0;
  EXPECT_EQ(g.saturate(i), Status::Ok);
  EXPECT_EQ(i, 49.0);
  i = 51.0;
  EXPECT_EQ(g.saturate(i), Status::Saturated);
  EXPECT_EQ(i, 50.0);
  i = -80.0;
  EXPECT_EQ(g.saturate(i), Status::Saturated);
  EXPECT_EQ(i, -50.0);
  i = -kInf;
  EXPECT_EQ(g.saturate(i), Status::Saturated);
  EXPECT_EQ(i, -50.0);
  g.accept(12.0);
  i = kNaN;
  EXPECT_EQ(g.saturate(i), Status::NonFiniteCommand);
  EXPECT_EQ(i, 12.0);
}

TEST(SampleGuard, ResetReturnsToPreStart) {
  SampleGuard g(guard_params());
  ASSERT_EQ(g.check(sample(5.0, 0.0)), Status::Ok);
  g.accept(10.0);
  EXPECT_EQ(g.check(sample(5.0, 0.0)), Status::TimeNotAdvancing);
  g.reset();
  EXPECT_TRUE(g.first_sample());
  EXPECT_EQ(g.consecutive_faults(), 0);
  EXPECT_EQ(g.last_good_current_mA(), 0.0);
  EXPECT_EQ(g.check(sample(0.0, 0.0)), Status::Ok);  // earlier time accepted after reset
}

TEST(SampleGuard, StatusNamesAreDistinct) {
  EXPECT_STREQ(status_name(Status::NonFiniteCommand), "non_finite_command");
  EXPECT_STREQ(status_name(Status::TimeNotAdvancing), "time_not_advancing");
  EXPECT_TRUE(is_error(Status::NonFiniteCommand));
  EXPECT_FALSE(is_error(Status::Recovered));
}

// ---------------------------------------------------------------------------------------------
// The same policy inside HgesoBacksteppingController, in a closed loop.

#include "ehs/rt/hgeso_controller.hpp"

namespace {

/// A crude plant stand-in: the nominal plant linearised at rest, exactly discretised (the
/// observer's own ZOH model with d = 0), driven by the applied current.
struct LinearPlant {
  DiscreteObserverModel m;
  double b;
  std::array<double, 4> z{0, 0, 0, 0};
  explicit LinearPlant(const ehs::model::Coefficients& c, double Ts)
      : m(discretise_observer(c, Ts)), b(ehs::model::beta(c, 0, 0, 0, 1.0)) {}
  void advance(double u) {
    std::array<double, 4> n{};
    for (std::size_t i = 0; i < 4; ++i) {
      n[i] = m.Gamma[i] * b * u;
      for (std::size_t j = 0; j < 4; ++j) n[i] += m.Phi[4 * i + j] * z[j];
    }
    z = n;
  }
};

HgesoControllerParams controller_params() {
  HgesoControllerParams p;
  p.axis.fault_decay_s = 0.01;
  p.axis.reinit_after_faults = 5;
  return p;
}

}  // namespace

TEST(ControllerFaults, EveryBadSampleGivesItsStatusAndAFiniteHeldDecayingCurrent) {
  const HgesoControllerParams p = controller_params();
  HgesoBacksteppingController c(p);
  LinearPlant plant(ehs::model::derive_coefficients(p.plant), p.axis.sample_time_s);
  AxisOutput out;
  int k = 0;
  for (; k < 300; ++k) {  // settle into tracking
    ASSERT_FALSE(is_error(c.step({k * 1e-3, plant.z[0], kNaN}, out)));
    plant.advance(out.current_mA);
  }
  const double last_good = out.current_mA;
  ASSERT_GT(std::fabs(last_good), 0.1);
  struct Bad {
    AxisInput in;
    Status expected;
  };
  const double t_last = (k - 1) * 1e-3;
  const Bad bad[] = {
      {{t_last + 1e-3, kNaN, kNaN}, Status::NonFinitePosition},
      {{t_last + 2e-3, kInf, kNaN}, Status::NonFinitePosition},
      {{t_last + 3e-3, -kInf, kNaN}, Status::NonFinitePosition},
      {{t_last + 4e-3, 0.05, kNaN}, Status::OutOfStroke},
      {{t_last, 0.0, kNaN}, Status::TimeNotAdvancing},          // repeated time stamp
      {{t_last - 1e-3, 0.0, kNaN}, Status::TimeNotAdvancing},   // decreasing time stamp
  };
  int n = 0;
  for (const Bad& b : bad) {
    ++n;
    EXPECT_EQ(c.step(b.in, out), b.expected) << "bad sample " << n;
    EXPECT_EQ(out.status, b.expected);
    ASSERT_TRUE(std::isfinite(out.current_mA));
    EXPECT_NEAR(out.current_mA, last_good * std::exp(-(n - 1) * 1e-3 / p.axis.fault_decay_s), 1e-12)
        << "bad sample " << n;
    for (double z : out.z_hat) EXPECT_TRUE(std::isfinite(z));
    EXPECT_TRUE(std::isfinite(out.reference_m));
    plant.advance(out.current_mA);
  }
  // Six faults > reinit_after_faults = 5: the observer restarts from the next good sample.
  const double t_good = t_last + 7e-3;
  EXPECT_EQ(c.step({t_good, plant.z[0], kNaN}, out), Status::Recovered);
  EXPECT_EQ(out.z_hat[0], plant.z[0]);
  EXPECT_EQ(out.z_hat[1], 0.0);
  EXPECT_EQ(out.z_hat[3], 0.0);
  EXPECT_TRUE(std::isfinite(out.current_mA));
}

TEST(ControllerFaults, ShortFaultKeepsTheObserverAndTrackingRecovers) {
  HgesoControllerParams p = controller_params();
  p.reference.frequency_Hz = 0.5;
  HgesoBacksteppingController c(p);
  LinearPlant plant(ehs::model::derive_coefficients(p.plant), p.axis.sample_time_s);
  AxisOutput out;
  double peak_before = 0.0, peak_after = 0.0;
  for (int k = 0; k <= 3000; ++k) {
    const double t = k * 1e-3;
    const bool fault = k >= 1500 && k < 1503;  // three NaN samples (<= reinit_after_faults)
    const Status s = c.step({t, fault ? kNaN : plant.z[0], kNaN}, out);
    if (fault) {
      EXPECT_EQ(s, Status::NonFinitePosition);
    } else if (k == 1503) {
      EXPECT_EQ(s, Status::Recovered);
      EXPECT_NE(out.z_hat[1], 0.0);  // not re-initialised: the estimate carried on
    } else {
      EXPECT_FALSE(is_error(s));
    }
    ASSERT_TRUE(std::isfinite(out.current_mA));
    const double e = std::fabs(plant.z[0] - out.reference_m);
    if (k >= 1000 && k < 1500) peak_before = std::max(peak_before, e);
    if (k >= 1700) peak_after = std::max(peak_after, e);
    plant.advance(out.current_mA);
  }
  EXPECT_LT(peak_before, 20e-6);
  EXPECT_LT(peak_after, 20e-6);  // recovered to the same accuracy
}

TEST(ControllerFaults, BadSamplesBeforeStartGiveZeroCurrent) {
  HgesoBacksteppingController c(controller_params());
  AxisOutput out;
  EXPECT_EQ(c.step({0.0, kNaN, kNaN}, out), Status::NonFinitePosition);
  EXPECT_EQ(out.current_mA, 0.0);
  for (double z : out.z_hat) EXPECT_EQ(z, 0.0);
  EXPECT_EQ(c.step({kNaN, 0.0, kNaN}, out), Status::TimeNotAdvancing);
  EXPECT_EQ(out.current_mA, 0.0);
  EXPECT_EQ(out.reference_m, 0.0);
  EXPECT_EQ(c.step({0.001, 0.002, kNaN}, out), Status::Recovered);
  EXPECT_EQ(out.z_hat[0], 0.002);  // first good sample initialises
}

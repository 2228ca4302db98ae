// The fault policy of axis_controller.hpp: SampleGuard on its own (exact, hand-computed values).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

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
    EXPECT_EQ(p.validate(), msg);
  };
  expect([](SampleGuardParams& p) { p.sample_time_s = 0.0; }, "sample_time_s: must be finite and > 0");
  expect([](SampleGuardParams& p) { p.sample_time_s = kNaN; }, "sample_time_s: must be finite and > 0");
  expect([](SampleGuardParams& p) { p.stroke_m = -1.0; }, "stroke_m: must be finite and > 0");
  expect([](SampleGuardParams& p) { p.stroke_m = kInf; }, "stroke_m: must be finite and > 0");
  expect([](SampleGuardParams& p) { p.rated_current_mA = 0.0; }, "rated_current_mA: must be finite and > 0");
  expect([](SampleGuardParams& p) { p.fault_decay_s = -0.1; }, "fault_decay_s: must be finite and > 0");
  expect([](SampleGuardParams& p) { p.reinit_after_faults = -1; }, "reinit_after_faults: must be >= 0");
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
  SampleGuardParams p = guard_params();
  p.pressure_used = true;
  SampleGuard used(p);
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
  EXPECT_EQ(g.check(sample(2.0, kNaN)), Status::NonFinitePosition);  // t = 2 rejected
  EXPECT_EQ(g.check(sample(1.5, 0.0)), Status::Recovered);            // 1.5 > 1.0 is fine
  EXPECT_DOUBLE_EQ(g.last_time_s(), 1.5);
  EXPECT_DOUBLE_EQ(g.last_interval_s(), 0.5);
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

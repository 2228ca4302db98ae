// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>

#include "support/limit_malloc.hpp"
#include "ehs/model/normal_form.hpp"
#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"

using namespace ehs;
using namespace ehs::rt;


namespace {

const model::Coefficients kC = model::derive_coefficients(model::PlantParams{});

// The nominal model (6) with the constant load F_L (no friction: the controller's model), plus
// e0' = x1d - x1: the state (x1, x2, x3, e0).
using X = std::array<double, 4>;

X nominal_rhs(const X& x, double u, double FL, const Reference& ref, double t) {
  const double sgn_u = model::sgn(u);
  const double drop = kC.Ps - sgn_u * x[2];
  return {x[1], -kC.a1 * x[0] - kC.a2 * x[1] + kC.a3 * x[2] - kC.inv_m * FL,
          -kC.h2 * x[1] - kC.h3 * x[2] + kC.bu * std::sqrt(drop > 0 ? drop : 0.0) * u, ref.at(t).r - x[0]};
}

template <class U>
X rk4(const X& x, double t, double h, double FL, const Reference& ref, U&& u_of) {
  auto add = [](const X& a, const X& b, double s) {
    return X{a[0] + s * b[0], a[1] + s * b[1], a[2] + s * b[2], a[3] + s * b[3]};
  };
  const X k1 = nominal_rhs(x, u_of(x, t), FL, ref, t);
  const X x2 = add(x, k1, h / 2);
  const X k2 = nominal_rhs(x2, u_of(x2, t + h / 2), FL, ref, t + h / 2);
  const X x3 = add(x, k2, h / 2);
  const X k3 = nominal_rhs(x3, u_of(x3, t + h / 2), FL, ref, t + h / 2);
  const X x4 = add(x, k3, h);
  const X k4 = nominal_rhs(x4, u_of(x4, t + h), FL, ref, t + h);
  X out;
  for (int i = 0; i < 4; ++i) out[i] = x[i] + h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
  return out;
}

ReferenceParams paper_sine() {
  ReferenceParams r;
  r.amplitude_m = 0.02;
  r.frequency_Hz = 0.5;  // 0.02 sin(pi t)
  return r;
}

}  // namespace

// [B1], [B2]: the analytic derivatives of x2d and x3d equal the time derivative along the nominal
// model (central differences of x2d(t), x3d(t) along an open-loop trajectory).
TEST(ConventionalBackstepping, VirtualControlDerivativesMatchFiniteDifferences) {
  const ConventionalBacksteppingGains g;
  const Reference ref(paper_sine());
  auto u_of = [](const X&, double t) { return 2.0 + 1.5 * std::sin(7.0 * t); };  // u > 0 throughout
  X x{0.001, 0.01, 3.0e6, 1e-4};
  double t = 0.0;
  const double dt = 1e-6;
  for (int k = 0; k < 200000; ++k, t += dt) x = rk4(x, t, dt, g.load_force_N, ref, u_of);  // to t = 0.2 s
  for (int check = 0; check < 3; ++check) {
    const double h = 1e-6;
    const X xp = rk4(x, t, h, g.load_force_N, ref, u_of);
    const X xm = rk4(x, t, -h, g.load_force_N, ref, u_of);
    auto law = [&](const X& s, double tt) {
      return conventional_backstepping_law(kC, g, {s[0], s[1], s[2], s[3]}, ref.at(tt));
    };
    const auto T0 = law(x, t), Tp = law(xp, t + h), Tm = law(xm, t - h);
    const double fd2 = (Tp.x2d - Tm.x2d) / (2 * h), fd3 = (Tp.x3d - Tm.x3d) / (2 * h);
    EXPECT_NEAR(T0.dx2d, fd2, 1e-6 * (std::fabs(fd2) + 1.0)) << "t " << t;
    EXPECT_NEAR(T0.dx3d, fd3, 1e-6 * (std::fabs(fd3) + 1e3)) << "t " << t;
    EXPECT_GT(std::fabs(T0.dx3d), 1e3);  // not trivially zero
    for (int k = 0; k < 50000; ++k, t += dt) x = rk4(x, t, dt, g.load_force_N, ref, u_of);
  }
}

// (72) by hand at one state: every intermediate quantity, printed gains.
TEST(ConventionalBackstepping, LawByHand) {
  const ConventionalBacksteppingGains g;
  const ConventionalBacksteppingState s{0.004, 0.05, 2.5e6, 1e-4};
  const ReferenceSample r{0.005, 0.06, -0.1, -0.3};
  const auto T = conventional_backstepping_law(kC, g, s, r);
  const double A = -kC.a1 * 0.004 - kC.a2 * 0.05 + kC.a3 * 2.5e6 - 1000.0 / 10.0;
  const double e1 = 0.001, de1 = 0.06 - 0.05, dde1 = -0.1 - A;
  const double x2d = 1300 * e1 + 0.06 + 10 * 1e-4, e2 = x2d - 0.05;
  const double dx2d = 1300 * de1 - 0.1 + 10 * e1, ddx2d = 1300 * dde1 - 0.3 + 10 * de1;
  const double x3d = (6000 * e2 + dx2d + kC.a1 * 0.004 + kC.a2 * 0.05 + 100.0 + e1) / kC.a3, e3 = x3d - 2.5e6;
  const double dx3d = (6000 * (dx2d - A) + ddx2d + kC.a1 * 0.05 + kC.a2 * A + de1) / kC.a3;
  const double N = 120 * e3 + dx3d + kC.h2 * 0.05 + kC.h3 * 2.5e6 + kC.a3 * e2;
  EXPECT_NEAR(T.accel, A, 1e-12);
  EXPECT_NEAR(T.e2, e2, 1e-12);
  EXPECT_NEAR(T.x3d / x3d, 1.0, 1e-12);
  EXPECT_NEAR(T.dx3d / dx3d, 1.0, 1e-12);
  EXPECT_NEAR(T.numerator / N, 1.0, 1e-12);
  EXPECT_NEAR(T.u_mA / (N / (kC.bu * std::sqrt(kC.Ps - model::sgn(N) * 2.5e6))), 1.0, 1e-12);
}

// Continuous time, exact states, nominal plant: (72) cancels the model, so the tracking error
// decays to (almost) nothing. Confirms the sign conventions and the symbol mapping of docs/paper-deviations.md item 4.
TEST(ConventionalBackstepping, TracksTheNominalPlantInContinuousTime) {
  const ConventionalBacksteppingGains g;
  const Reference ref(paper_sine());
  auto u_of = [&](const X& s, double t) {
    return conventional_backstepping_law(kC, g, {s[0], s[1], s[2], s[3]}, ref.at(t)).u_mA;
  };
  X x{0.0, 0.0, 0.0, 0.0};
  double t = 0.0, max_late = 0.0, max_u = 0.0;
  const double h = 2e-6;
  for (int k = 0; k < 500000; ++k, t += h) {  // 1 s
    x = rk4(x, t, h, g.load_force_N, ref, u_of);
    if (t > 0.5) max_late = std::max(max_late, std::fabs(x[0] - ref.at(t + h).r));
    max_u = std::max(max_u, std::fabs(u_of(x, t + h)));
  }
  EXPECT_LT(max_late, 1e-6);
  EXPECT_LT(max_u, 50.0);
}

namespace {

// A sampled loop on the nominal plant (the controller's own model, F_L = 1000 N, no friction):
// RK4 with 10 sub-steps per sample, zero-order hold. Returns the largest |x1 - x1d| over the
// second half; fails the test on any negative status or non-finite current.
double run_sampled_nominal(AxisController& c, double duration_s, bool give_pressure) {
  const double Ts = c.sample_time_s(), FL = 1000.0;
  const Reference ref(paper_sine());
  X x{0.0, 0.0, 0.0, 0.0};
  double worst = 0.0;
  const int n = static_cast<int>(std::lround(duration_s / Ts));
  AxisOutput out;
  for (int k = 0; k <= n; ++k) {
    const double t = k * Ts;
    AxisInput in;
    in.time_s = t;
    in.position_m = x[0];
    if (give_pressure) in.load_pressure_Pa = x[2];
    const Status s = c.step(in, out);
    EXPECT_FALSE(is_error(s)) << status_name(s) << " at t " << t;
    EXPECT_TRUE(std::isfinite(out.current_mA));
    if (t >= 0.5 * duration_s) worst = std::max(worst, std::fabs(x[0] - ref.at(t).r));
    const double u = out.current_mA;
    for (int j = 0; j < 10; ++j)
      x = rk4(x, t + j * Ts / 10, Ts / 10, FL, ref, [u](const X&, double) { return u; });
  }
  return worst;
}

}  // namespace

// Both pressure sources, printed gains, sampled at 10 kHz (where k2b Ts = 0.6): both track.
// (At 1 kHz the printed gains are beyond the sampled loop's reach: docs/baselines.md.)
TEST(ConventionalBackstepping, SampledBothPressureSourcesTrack) {
  ConventionalBacksteppingParams p;
  p.reference = paper_sine();
  p.axis.sample_time_s = 1e-4;
  p.pressure_source = PressureSource::Sensor;
  ConventionalBackstepping sensor(p);
  EXPECT_LT(run_sampled_nominal(sensor, 1.0, true), 5e-6);
  p.pressure_source = PressureSource::Observer;
  p.observer.bandwidth_rad_s = 1500.0;
  ConventionalBackstepping observer(p);
  // The observer mode is given no pressure (NaN) and still tracks.
  EXPECT_LT(run_sampled_nominal(observer, 1.0, false), 2e-5);
}

// Sensor mode needs the pressure: a NaN pressure is rejected; the observer mode ignores it.
TEST(ConventionalBackstepping, PressureSourceDecidesWhetherPressureIsRequired) {
  ConventionalBacksteppingParams p;
  AxisOutput out;
  ConventionalBackstepping sensor(p);
  EXPECT_EQ(sensor.step({0.0, 0.0}, out), Status::NonFinitePressure);
  EXPECT_EQ(out.current_mA, 0.0);
  EXPECT_EQ(sensor.step({1e-3, 0.0, 2.0e6}, out), Status::Recovered);
  EXPECT_DOUBLE_EQ(out.z_hat[2], 2.0e6);  // the measured pressure is used as x3
  p.pressure_source = PressureSource::Observer;
  ConventionalBackstepping observer(p);
  EXPECT_EQ(observer.step({0.0, 0.001}, out), Status::Ok);
  // At the first sample the observer is (y, 0, 0, 0): x3_hat = (a1 y + a4 F_L)/a3.
  EXPECT_NEAR(out.z_hat[2], (kC.a1 * 0.001 + kC.inv_m * 1000.0) / kC.a3, 1e-6);
}

// The sampled velocity, its optional filter and the integral e0, by hand.
TEST(ConventionalBackstepping, DifferencedVelocityFilterAndIntegralByHand) {
  ConventionalBacksteppingParams p;
  p.reference.amplitude_m = 0.0;
  p.reference.offset_m = 0.002;  // constant x1d = 2 mm
  AxisOutput out;
  {
    ConventionalBackstepping c(p);
    (void)c.step({0.0, 0.0, 0.0}, out);
    EXPECT_DOUBLE_EQ(out.z_hat[1], 0.0);  // no velocity at the first sample
    EXPECT_DOUBLE_EQ(c.last_terms().e1, 0.002);
    (void)c.step({1e-3, 2.1e-5, 0.0}, out);  // one 12-bit LSB in one period
    EXPECT_NEAR(out.z_hat[1], 0.021, 1e-12);
    // e0 = 0 at the first sample, then += dt e1: 1e-3 (0.002 - 2.1e-5)
    const auto& T = c.last_terms();
    EXPECT_NEAR(T.x2d, 1300.0 * (0.002 - 2.1e-5) + 10.0 * 1e-3 * (0.002 - 2.1e-5), 1e-12);
  }
  p.velocity_filter_rad_s = 100.0;
  ConventionalBackstepping f(p);
  (void)f.step({0.0, 0.0, 0.0}, out);
  (void)f.step({1e-3, 2.1e-5, 0.0}, out);
  const double a = 1.0 - std::exp(-0.1);
  EXPECT_NEAR(out.z_hat[1], a * 0.021, 1e-12);
  (void)f.step({2e-3, 2.1e-5, 0.0}, out);  // raw velocity 0 now
  EXPECT_NEAR(out.z_hat[1], (1.0 - a) * a * 0.021, 1e-12);
}

TEST(ConventionalBackstepping, ValidateNamesFieldAndRule) {
  auto msg = [](const ConventionalBacksteppingParams& p) {
    try {
      ConventionalBackstepping c(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  ConventionalBacksteppingParams p;
  EXPECT_EQ(p.validate(), "");
  p.gains.k1b = 0.0;
  EXPECT_NE(msg(p).find("backstepping.k1b"), std::string::npos);
  p = {};
  p.gains.k0b = -1.0;
  EXPECT_NE(msg(p).find("backstepping.k0b"), std::string::npos);
  p = {};
  p.gains.k2b = NAN;
  EXPECT_NE(msg(p).find("backstepping.k2b"), std::string::npos);
  p = {};
  p.gains.k3b = -5.0;
  EXPECT_NE(msg(p).find("backstepping.k3b"), std::string::npos);
  p = {};
  p.gains.load_force_N = INFINITY;
  EXPECT_NE(msg(p).find("backstepping.load_force_N"), std::string::npos);
  p = {};
  p.axis.sample_time_s = 0.0;
  EXPECT_NE(msg(p).find("axis.sample_time_s"), std::string::npos);
  p = {};
  p.velocity_filter_rad_s = -1.0;
  EXPECT_NE(msg(p).find("backstepping.velocity_filter_rad_s"), std::string::npos);
  p = {};
  p.axis.rated_current_mA = 0.0;
  EXPECT_NE(msg(p).find("axis.rated_current_mA"), std::string::npos);
  p = {};
  p.pressure_source = PressureSource::Observer;
  p.observer.bandwidth_rad_s = -1.0;
  EXPECT_NE(msg(p).find("bandwidth"), std::string::npos);
  p.pressure_source = PressureSource::Sensor;  // the observer settings are unused then
  EXPECT_EQ(p.validate(), "");
  const auto v = sampled_1khz_variant(ConventionalBacksteppingParams{});
  EXPECT_DOUBLE_EQ(v.gains.k2b, 1500.0);
  EXPECT_DOUBLE_EQ(v.gains.k1b, 1300.0);
  EXPECT_DOUBLE_EQ(v.velocity_filter_rad_s, 300.0);
  EXPECT_DOUBLE_EQ(v.gains.k0b, 10.0);
  const auto w = tuned_1khz_variant(ConventionalBacksteppingParams{});
  EXPECT_DOUBLE_EQ(w.gains.k0b, 1.0e5);
  EXPECT_DOUBLE_EQ(w.gains.k2b, 1500.0);
  EXPECT_DOUBLE_EQ(w.velocity_filter_rad_s, 300.0);
}

namespace {

// The three baselines, built for the shared-behaviour tests below.
std::unique_ptr<AxisController> make_baseline(int which) {
  switch (which) {
    case 0: {
      ConventionalBacksteppingParams p;
      p.pressure_source = PressureSource::Observer;
      return std::make_unique<ConventionalBackstepping>(p);
    }
    case 1: {
      ConventionalBacksteppingParams p;  // sensor mode
      return std::make_unique<ConventionalBackstepping>(p);
    }
    case 2:
      return std::make_unique<PidController>(PidControllerParams{});
    default:
      return std::make_unique<LadrcController>(LadrcControllerParams{});
  }
}

const char* kBaselineNames[] = {"backstepping/observer", "backstepping/sensor", "pid", "ladrc"};

}  // namespace

// Every baseline follows the one fault policy of axis_controller.hpp (SampleGuard): named
// status, held then decaying current, Recovered, never NaN.
TEST(BaselineControllers, ShareTheFaultPolicy) {
  const double Ts = 1e-3, decay = 0.02;  // the defaults of every baseline
  for (int w = 0; w < 4; ++w) {
    SCOPED_TRACE(kBaselineNames[w]);
    auto c = make_baseline(w);
    AxisOutput out;
    auto good = [&](int k) {
      AxisInput in{k * Ts, 0.004 * std::sin(3.0 * k * Ts) + 0.001, 1.0e6};
      return c->step(in, out);
    };
    for (int k = 0; k < 50; ++k) EXPECT_FALSE(is_error(good(k)));
    const double held = out.current_mA;
    ASSERT_TRUE(std::isfinite(held));
    const double nan = std::numeric_limits<double>::quiet_NaN();
    EXPECT_EQ(c->step({50 * Ts, nan, 1.0e6}, out), Status::NonFinitePosition);
    EXPECT_DOUBLE_EQ(out.current_mA, held);  // first rejected sample: hold
    EXPECT_EQ(c->step({51 * Ts, INFINITY, 1.0e6}, out), Status::NonFinitePosition);
    EXPECT_NEAR(out.current_mA, held * std::exp(-Ts / decay), 1e-12);
    EXPECT_EQ(c->step({52 * Ts, 0.05, 1.0e6}, out), Status::OutOfStroke);
    EXPECT_NEAR(out.current_mA, held * std::exp(-2 * Ts / decay), 1e-12);
    EXPECT_EQ(c->step({49 * Ts, 0.001, 1.0e6}, out), Status::TimeNotAdvancing);  // not after t_49
    EXPECT_EQ(c->step({nan, 0.001, 1.0e6}, out), Status::TimeNotAdvancing);
    EXPECT_TRUE(std::isfinite(out.current_mA));
    EXPECT_EQ(good(55), Status::Recovered);
    EXPECT_TRUE(std::isfinite(out.current_mA));
    for (int k = 56; k < 80; ++k) {
      const Status s = good(k);
      EXPECT_TRUE(s == Status::Ok || s == Status::Saturated) << status_name(s);
      EXPECT_TRUE(std::isfinite(out.current_mA));
      EXPECT_LE(std::fabs(out.current_mA), 50.0);
    }
    // reset(): back to start-up (a NaN before any good sample gives zero current).
    c->reset();
    EXPECT_EQ(c->step({0.0, nan, 1.0e6}, out), Status::NonFinitePosition);
    EXPECT_DOUBLE_EQ(out.current_mA, 0.0);
    EXPECT_EQ(good(1), Status::Recovered);
  }
}

// No heap allocation while stepping: 100 000 steps of every baseline, faults included.
TEST(BaselineControllers, NoHeapAllocationWhileStepping) {
  // The counter itself works.
  {
    ehs::test::CountAllocations counter;
    void* probe = ::operator new(sizeof(double));  // a direct call cannot be elided like a new-expression
    counter.stop();
    ::operator delete(probe);
    ASSERT_EQ(counter.count(), 1);
  }

  for (int w = 0; w < 4; ++w) {
    SCOPED_TRACE(kBaselineNames[w]);
    auto c = make_baseline(w);  // setup may allocate
    AxisOutput out;
    double sum = 0.0;
    ehs::test::CountAllocations counter;
    for (int k = 0; k < 100000; ++k) {
      const double t = k * 1e-3;
      AxisInput in{t, 0.02 * std::sin(3.14159 * t), 1.0e6};
      if (k % 997 == 0) in.position_m = std::numeric_limits<double>::quiet_NaN();
      (void)c->step(in, out);
      sum += out.current_mA;
      if (k == 50000) c->reset();
    }
    counter.stop();
    EXPECT_EQ(counter.count(), 0);
    EXPECT_TRUE(std::isfinite(sum));
  }
}

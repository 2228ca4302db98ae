// SPDX-License-Identifier: BSD-3-Clause
// HgesoBacksteppingController: parameter rules, the k_d bound, start-up, reset, saturation, and
// closed-loop tracking on a simulated plant (RK4 between samples, ZOH on the current).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/sim/true_plant.hpp"

using namespace ehs;
using namespace ehs::rt;

namespace {

/// Closed loop of `ctl` with a TruePlant, RK4 with 20 sub-steps per sample, ideal sensor.
/// Returns max |x1 - x1d| over the second half of the run.
double steady_peak_error(AxisController& ctl, const sim::TruePlant& plant, double duration_s) {
  const double Ts = ctl.sample_time_s();
  const int n = static_cast<int>(std::lround(duration_s / Ts));
  const int sub = 20;
  const double h = Ts / sub;
  sim::PlantState x{0.0, 0.0, 0.0};
  double peak = 0.0;
  for (int k = 0; k <= n; ++k) {
    const double t = k * Ts;
    AxisInput in;
    in.time_s = t;
    in.position_m = x[0];
    AxisOutput out;
    const Status s = ctl.step(in, out);
    EXPECT_FALSE(is_error(s)) << "t = " << t << ": " << status_name(s);
    if (t >= 0.5 * duration_s) peak = std::max(peak, std::fabs(x[0] - out.reference_m));
    const double u = out.current_mA;
    for (int j = 0; j < sub; ++j) {
      const double tt = t + j * h;
      const auto k1 = plant.derivative(x, u, tt);
      sim::PlantState a{}, b{}, c{};
      for (std::size_t i = 0; i < 3; ++i) a[i] = x[i] + 0.5 * h * k1[i];
      const auto k2 = plant.derivative(a, u, tt + 0.5 * h);
      for (std::size_t i = 0; i < 3; ++i) b[i] = x[i] + 0.5 * h * k2[i];
      const auto k3 = plant.derivative(b, u, tt + 0.5 * h);
      for (std::size_t i = 0; i < 3; ++i) c[i] = x[i] + h * k3[i];
      const auto k4 = plant.derivative(c, u, tt + h);
      for (std::size_t i = 0; i < 3; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    if (!std::isfinite(x[0])) return std::numeric_limits<double>::infinity();
  }
  return peak;
}

sim::TruePlant nominal_plant_without_friction_or_load() {
  sim::FrictionParams f;
  f.fv_Ns_per_m = 0.0;
  f.fc_N = 0.0;
  f.fs_N = 0.0;
  sim::LoadParams l;
  l.value_N = 0.0;
  return sim::TruePlant(model::PlantParams{}, f, l);
}

std::string message_of(const HgesoControllerParams& p) {
  try {
    HgesoBacksteppingController c(p);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

}  // namespace

TEST(HgesoController, DefaultsAreValid) {
  HgesoControllerParams p;
  EXPECT_EQ(p.validate(), "");
  EXPECT_EQ(p.axis.sample_time_s, 1e-3);
  EXPECT_EQ(p.axis.rated_current_mA, 50.0);
  EXPECT_EQ(p.axis.stroke_m, 0.043);
  EXPECT_EQ(p.kappa, 0.5);
}

TEST(HgesoController, ValidateNamesFieldAndRuleAndConstructorThrowsIt) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto expect = [](auto mutate, const std::string& msg) {
    HgesoControllerParams p;
    mutate(p);
    EXPECT_NE(p.validate().find(msg), std::string::npos) << "got: " << p.validate() << " want: " << msg;
    EXPECT_EQ(message_of(p), p.validate());
  };
  expect([](HgesoControllerParams& p) { p.plant.Vt_m3 = -1.0; }, "plant.Vt: must be finite and > 0");
  expect([](HgesoControllerParams& p) { p.gains.k1 = 0.0; }, "controller.k1: must be finite and > 0");
  expect([&](HgesoControllerParams& p) { p.reference.amplitude_m = nan; }, "reference.amplitude");
  expect([](HgesoControllerParams& p) { p.axis.sample_time_s = 0.0; }, "axis.sample_time_s: must be in [1e-06, 1]");
  expect([](HgesoControllerParams& p) { p.observer.bandwidth_rad_s = -5.0; },
         "observer.bandwidth_rad_s: must be finite and > 0");
  expect([&](HgesoControllerParams& p) { p.observer.gains = {1.0, nan, 1.0, 1.0}; },
         "observer.gains: give all four");
  expect([](HgesoControllerParams& p) { p.observer.gains = {0.0, 0.0, 0.0, 0.0}; },
         "observer.gains: the discrete error dynamics (I - Lc C) Phi are not stable");
  expect([](HgesoControllerParams& p) { p.axis.rated_current_mA = 0.0; }, "axis.rated_current_mA: must be finite and > 0");
  expect([&](HgesoControllerParams& p) { p.axis.stroke_m = nan; }, "axis.stroke_m: must be finite and > 0");
  expect([](HgesoControllerParams& p) { p.axis.fault_decay_s = 0.0; }, "axis.fault_decay_s: must be finite and > 0");
  expect([](HgesoControllerParams& p) { p.axis.reinit_after_faults = -2; }, "axis.reinit_after_faults: must be >= 0");
  expect([](HgesoControllerParams& p) { p.kappa = 0.0; }, "kappa: must be in (0, 1]");
  expect([](HgesoControllerParams& p) { p.kappa = 1.5; }, "kappa: must be in (0, 1]");
  expect([](HgesoControllerParams& p) { p.law_lead_samples = -0.1; }, "law_lead_samples: must be in [0, 2]");
  expect([](HgesoControllerParams& p) { p.law_lead_samples = 3.0; }, "law_lead_samples: must be in [0, 2]");
}

TEST(HgesoController, NonlinearGainBoundIsKappaOverTsMinusK3) {
  HgesoControllerParams p;  // kappa 0.5, Ts 1 ms, k3 350
  EXPECT_DOUBLE_EQ(p.kd_bound_rad_s(), 150.0);
  EXPECT_DOUBLE_EQ(HgesoBacksteppingController(p).kd_max_rad_s(), 150.0);
  p.gains.kd_max_rad_s = 100.0;  // a tighter user bound wins
  EXPECT_DOUBLE_EQ(p.kd_bound_rad_s(), 100.0);
  p = HgesoControllerParams{};
  p.kappa = 0.3;  // kappa / Ts < k3: no nonlinear gain at all
  EXPECT_DOUBLE_EQ(p.kd_bound_rad_s(), 0.0);
  p = HgesoControllerParams{};
  p.axis.sample_time_s = 1e-4;
  EXPECT_DOUBLE_EQ(p.kd_bound_rad_s(), 5000.0 - 350.0);
}

TEST(HgesoController, FirstSampleInitialisesObserverAndKdIsBounded) {
  HgesoBacksteppingController c(HgesoControllerParams{});
  AxisOutput out;
  EXPECT_EQ(c.step({0.0, 0.004, std::numeric_limits<double>::quiet_NaN()}, out), Status::Ok);
  EXPECT_EQ(out.z_hat[0], 0.004);
  EXPECT_EQ(out.z_hat[1], 0.0);
  EXPECT_EQ(out.z_hat[2], 0.0);
  EXPECT_EQ(out.z_hat[3], 0.0);
  EXPECT_TRUE(std::isfinite(out.current_mA));
  EXPECT_EQ(out.reference_m, 0.0);  // 0.02 sin(pi * 0)
  EXPECT_LE(out.k_d, c.kd_max_rad_s());
  EXPECT_EQ(out.status, Status::Ok);
}

TEST(HgesoController, SaturatesAtRatedCurrent) {
  HgesoControllerParams p;
  p.axis.rated_current_mA = 5.0;
  HgesoBacksteppingController c(p);
  AxisOutput out;
  ASSERT_FALSE(is_error(c.step({0.0, 0.0, 0.0}, out)));
  // 30 mm behind a reference that starts at 0: a huge command, clipped.
  EXPECT_EQ(c.step({0.001, -0.03, 0.0}, out), Status::Saturated);
  EXPECT_EQ(std::fabs(out.current_mA), 5.0);
  EXPECT_EQ(out.status, Status::Saturated);
}

TEST(HgesoController, ResetReproducesAFreshController) {
  HgesoBacksteppingController a(HgesoControllerParams{});
  HgesoBacksteppingController b(HgesoControllerParams{});
  auto run = [](HgesoBacksteppingController& c, std::vector<double>& u) {
    AxisOutput out;
    for (int k = 0; k < 50; ++k) {
      c.step({k * 1e-3, 0.001 * std::sin(0.1 * k), 0.0}, out);
      u.push_back(out.current_mA);
    }
  };
  std::vector<double> ua, ub, ua2;
  run(a, ua);
  run(b, ub);
  a.reset();
  run(a, ua2);
  EXPECT_EQ(ua, ub);
  EXPECT_EQ(ua, ua2);  // bit for bit, including the time stamps restarting at 0
}

TEST(HgesoController, TracksTheSlowSineOnTheNominalPlant) {
  HgesoBacksteppingController c(HgesoControllerParams{});
  const double peak = steady_peak_error(c, nominal_plant_without_friction_or_load(), 4.0);
  EXPECT_LT(peak, 5e-6) << peak;
}

// The lead of half a sample compensates the mean delay of the zero-order hold; without it the
// fast sine error on the nominal plant is several times larger (docs/realtime-core.md).
TEST(HgesoController, HalfSampleLeadReducesTheSampledTrackingError) {
  HgesoControllerParams p;
  p.reference.frequency_Hz = 2.0;
  HgesoBacksteppingController lead(p);
  p.law_lead_samples = 0.0;
  HgesoBacksteppingController no_lead(p);
  const auto plant = nominal_plant_without_friction_or_load();
  const double e_lead = steady_peak_error(lead, plant, 2.0);
  const double e_none = steady_peak_error(no_lead, plant, 2.0);
  EXPECT_LT(e_lead, 40e-6) << e_lead;
  EXPECT_GT(e_none, 2.0 * e_lead) << e_none << " vs " << e_lead;
}

TEST(HgesoController, InterfaceReportsSampleTime) {
  HgesoControllerParams p;
  p.axis.sample_time_s = 5e-4;
  HgesoBacksteppingController c(p);
  const AxisController& base = c;
  EXPECT_EQ(base.sample_time_s(), 5e-4);
}

// ---------------------------------------------------------------------------------------------
// The C ABI (ehs_rt.h) mirrors the C++ API.
#include "ehs/rt/ehs_rt.h"

TEST(HgesoControllerCApi, DefaultsMatchTheCppDefaultsAndStepsMatch) {
  ehs_rt_params cp;
  ehs_rt_default_params(&cp);
  char err[128] = "x";
  ehs_rt_controller* h = nullptr;
  ASSERT_EQ(ehs_rt_create(&cp, &h, err, sizeof err), EHS_RT_OK);
  EXPECT_STREQ(err, "");
  HgesoBacksteppingController cpp(HgesoControllerParams{});
  for (int k = 0; k < 20; ++k) {
    const double y = (k == 10) ? std::numeric_limits<double>::quiet_NaN() : 1e-4 * k;
    ehs_rt_input in;
    ehs_rt_default_input(&in);
    in.time_s = k * 1e-3;
    in.position_m = y;
    ehs_rt_output out;
    out.struct_size = sizeof out;
    AxisOutput ref;
    const ehs_rt_status s = ehs_rt_step(h, &in, &out);
    const Status r = cpp.step({in.time_s, in.position_m, in.load_pressure_Pa}, ref);
    EXPECT_EQ(static_cast<int>(s), static_cast<int>(r));
    EXPECT_EQ(out.current_mA, ref.current_mA);
    EXPECT_EQ(out.z_hat[3], ref.z_hat[3]);
    for (int i = 0; i < EHS_RT_MAX_DIAGNOSTICS; ++i) EXPECT_EQ(out.diagnostics[i], ref.diagnostics[static_cast<std::size_t>(i)]);
  }
  EXPECT_EQ(ehs_rt_diagnostic_count(h), 5);
  EXPECT_STREQ(ehs_rt_diagnostic_name(h, 4), "k_d");
  EXPECT_STREQ(ehs_rt_diagnostic_unit(h, 4), "rad/s");
  EXPECT_STREQ(ehs_rt_diagnostic_name(h, 5), "");
  ehs_rt_reset(h);
  ehs_rt_destroy(h);
}

TEST(HgesoControllerCApi, RejectsBadArgumentsWithMessages) {
  ehs_rt_params cp;
  ehs_rt_default_params(&cp);
  char err[256];
  ehs_rt_controller* h = reinterpret_cast<ehs_rt_controller*>(&cp);  // must be overwritten
  cp.kappa = 2.0;
  EXPECT_EQ(ehs_rt_create(&cp, &h, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_EQ(h, nullptr);
  EXPECT_NE(std::string(err).find("kappa: must be in (0, 1]"), std::string::npos) << err;
  char tiny[8];
  EXPECT_EQ(ehs_rt_create(&cp, &h, tiny, sizeof tiny), EHS_RT_INVALID_PARAMS);
  EXPECT_EQ(std::string(tiny), "kappa: ");  // truncated, NUL-terminated
  EXPECT_EQ(ehs_rt_create(&cp, &h, nullptr, 0), EHS_RT_INVALID_PARAMS);
  ehs_rt_default_params(&cp);
  cp.reference_kind = 7;
  EXPECT_EQ(ehs_rt_create(&cp, &h, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_NE(std::string(err).find("reference_kind"), std::string::npos);
  EXPECT_EQ(ehs_rt_create(nullptr, &h, err, sizeof err), EHS_RT_NULL_ARGUMENT);
  EXPECT_EQ(ehs_rt_create(&cp, nullptr, err, sizeof err), EHS_RT_NULL_ARGUMENT);
  EXPECT_EQ(ehs_rt_step(nullptr, nullptr, nullptr), EHS_RT_NULL_ARGUMENT);
  EXPECT_STREQ(ehs_rt_status_name(EHS_RT_OUT_OF_STROKE), "out_of_stroke");
  EXPECT_STREQ(ehs_rt_status_name(EHS_RT_INVALID_PARAMS), "invalid_params");
  ehs_rt_reset(nullptr);
  ehs_rt_destroy(nullptr);
}

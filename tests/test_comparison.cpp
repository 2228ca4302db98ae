#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ehs/analysis/comparison.hpp"

using namespace ehs;

namespace {

// A synthetic run: x1d = 0.02 sin(pi t), x1 = x1d delayed by `lag` plus a start-up error that
// vanishes by t = 1 s, u a square wave of +-amp toggling every `toggle` rows.
sim::RunResult synthetic_run(double lag, double amp, int toggle) {
  sim::RunResult run;
  const double Ts = 1e-3;
  for (int i = 0; i <= 4000; ++i) {
    sim::TraceRow r;
    r.t = i * Ts;
    r.x1d = 0.02 * std::sin(std::numbers::pi * r.t);
    r.x1 = 0.02 * std::sin(std::numbers::pi * (r.t - lag)) + (r.t < 1.0 ? 0.005 * (1.0 - r.t) : 0.0);
    r.u = ((i / toggle) % 2 == 0) ? amp : -amp;
    run.trace.push_back(r);
  }
  return run;
}

}  // namespace

TEST(Comparison, MetricsOfASyntheticRun) {
  const double lag = 0.0123;
  const auto run = synthetic_run(lag, 3.0, 10);
  const auto c = analysis::comparison_metrics(run);
  EXPECT_TRUE(c.completed);
  EXPECT_DOUBLE_EQ(c.duration_s, 4.0);
  // Steady part (t >= 2): pure delay, peak error 0.02 * 2 sin(pi lag / 2) <= 0.02 pi lag.
  const double steady_peak = 0.04 * std::sin(std::numbers::pi * lag / 2.0);
  EXPECT_NEAR(c.steady_peak_error_m, steady_peak, 1e-6);
  EXPECT_NEAR(c.peak_error_m, 0.005 - 0.02 * std::sin(std::numbers::pi * lag), 1e-9);  // t = 0
  EXPECT_GT(c.rms_error_m, c.steady_rms_error_m);
  EXPECT_NEAR(c.phase_lag_s, lag, 1e-4);
  EXPECT_DOUBLE_EQ(c.peak_current_mA, 3.0);
  // 4001 rows toggling every 10: 400 jumps of 6 mA; 200 of them in the steady half.
  EXPECT_NEAR(c.current_total_variation_mA, 400 * 6.0, 1e-9);
  EXPECT_NEAR(c.steady_current_total_variation_mA, 200 * 6.0, 6.0 + 1e-9);
}

TEST(Comparison, RatioAndIncompleteRuns) {
  auto a = analysis::comparison_metrics(synthetic_run(0.01, 1.0, 5));
  auto b = analysis::comparison_metrics(synthetic_run(0.03, 1.0, 5));
  EXPECT_NEAR(analysis::peak_error_ratio(a, b), a.peak_error_m / b.peak_error_m, 1e-15);
  analysis::ComparisonMetrics zero;
  EXPECT_TRUE(std::isnan(analysis::peak_error_ratio(a, zero)));

  sim::RunResult diverged;
  diverged.status = sim::RunStatus::Diverged;
  diverged.message = "diverged at t = 0.1 s";
  const auto d = analysis::comparison_metrics(diverged);
  EXPECT_FALSE(d.completed);
  EXPECT_EQ(d.message, "diverged at t = 0.1 s");
  EXPECT_TRUE(std::isnan(d.phase_lag_s));
  EXPECT_EQ(d.peak_error_m, 0.0);
}

// SPDX-License-Identifier: BSD-3-Clause
// analysis::tracking_metrics on hand-made traces, values by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ehs/analysis/metrics.hpp"

using ehs::analysis::tracking_metrics;
using ehs::analysis::TrackingMetrics;
using ehs::sim::TraceRow;

namespace {

std::vector<TraceRow> trace(const std::vector<double>& t, const std::vector<double>& x1d,
                            const std::vector<double>& x1, const std::vector<double>& u) {
  std::vector<TraceRow> rows(t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    rows[i].t = t[i];
    rows[i].x1d = x1d[i];
    rows[i].x1 = x1[i];
    rows[i].u = u[i];
  }
  return rows;
}

}  // namespace

// t = 0..4, errors x1 - x1d = (0.1, -0.2, 0.05, -0.03, 0.04), u = (1, -3, 2, 2, -1).
// Steady = the second half, t >= 2: errors 0.05, 0.03, 0.04.
//   peak 0.2, rms sqrt((0.01 + 0.04 + 0.0025 + 0.0009 + 0.0016)/5) = sqrt(0.011),
//   steady peak 0.05, steady rms sqrt(0.005/3), max |u| 3, total variation 4 + 5 + 0 + 3 = 12.
TEST(Metrics, HandMadeTrace) {
  const auto rows = trace({0, 1, 2, 3, 4}, {1.0, 1.0, 0.0, 0.5, -0.5}, {1.1, 0.8, 0.05, 0.47, -0.46},
                          {1, -3, 2, 2, -1});
  const TrackingMetrics m = tracking_metrics(rows);
  EXPECT_DOUBLE_EQ(m.duration_s, 4.0);
  EXPECT_NEAR(m.peak_error_m, 0.2, 1e-15);
  EXPECT_NEAR(m.rms_error_m, std::sqrt(0.011), 1e-15);
  EXPECT_NEAR(m.steady_peak_error_m, 0.05, 1e-15);
  EXPECT_NEAR(m.steady_rms_error_m, std::sqrt(0.005 / 3.0), 1e-15);
  EXPECT_EQ(m.max_abs_current_mA, 3.0);
  EXPECT_EQ(m.current_total_variation_mA, 12.0);
}

// The steady part is the second half of the recorded span: with t = 1..5 it starts at t = 3,
// so the large error at t = 2 is not steady. The row at exactly the midpoint counts as steady.
TEST(Metrics, SecondHalfOfTheRecordedSpan) {
  const auto rows = trace({1, 2, 3, 4, 5}, {0, 0, 0, 0, 0}, {0.0, 0.9, -0.3, 0.1, 0.2}, {0, 0, 0, 0, 0});
  const TrackingMetrics m = tracking_metrics(rows);
  EXPECT_DOUBLE_EQ(m.duration_s, 4.0);
  EXPECT_EQ(m.peak_error_m, 0.9);
  EXPECT_EQ(m.steady_peak_error_m, 0.3);
  EXPECT_NEAR(m.steady_rms_error_m, std::sqrt((0.09 + 0.01 + 0.04) / 3.0), 1e-15);
  EXPECT_EQ(m.max_abs_current_mA, 0.0);
  EXPECT_EQ(m.current_total_variation_mA, 0.0);
}

TEST(Metrics, EmptyAndSingleRowTraces) {
  const TrackingMetrics e = tracking_metrics({});
  EXPECT_EQ(e.peak_error_m, 0.0);
  EXPECT_EQ(e.steady_peak_error_m, 0.0);
  EXPECT_EQ(e.rms_error_m, 0.0);
  EXPECT_EQ(e.steady_rms_error_m, 0.0);
  EXPECT_EQ(e.duration_s, 0.0);
  const TrackingMetrics one = tracking_metrics(trace({0.5}, {0.01}, {0.013}, {-7}));
  EXPECT_EQ(one.duration_s, 0.0);
  EXPECT_NEAR(one.peak_error_m, 0.003, 1e-17);
  EXPECT_NEAR(one.steady_peak_error_m, 0.003, 1e-17);  // the only row is its own second half
  EXPECT_NEAR(one.rms_error_m, 0.003, 1e-17);
  EXPECT_EQ(one.max_abs_current_mA, 7.0);
  EXPECT_EQ(one.current_total_variation_mA, 0.0);
}

// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/analysis/comparison.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <vector>

#include "ehs/analysis/metrics.hpp"

namespace ehs::analysis {

ComparisonMetrics comparison_metrics(const sim::RunResult& run, const ComparisonOptions& options) {
  MetricsAccumulator acc(options.lag_on_steady_part ? MetricsAccumulator::Keep::Steady : MetricsAccumulator::Keep::All);
  if (!run.trace.empty()) {
    acc.begin(run.trace.front().t, run.trace.back().t);
    for (const auto& r : run.trace) acc.sample(r);
  }
  return comparison_metrics(acc, run.status == sim::RunStatus::Completed, run.message, options);
}

ComparisonMetrics comparison_metrics(const MetricsAccumulator& acc, bool completed, const std::string& message,
                                     const ComparisonOptions& options) {
  const auto needed = options.lag_on_steady_part ? MetricsAccumulator::Keep::Steady : MetricsAccumulator::Keep::All;
  if (acc.kept() != needed) {
    throw std::invalid_argument("comparison_metrics: the accumulator must keep the samples the phase lag is measured on");
  }
  ComparisonMetrics c;
  c.completed = completed;
  c.message = message;
  c.phase_lag_s = std::numeric_limits<double>::quiet_NaN();
  if (acc.count() == 0) return c;

  const TrackingMetrics m = acc.metrics();
  c.duration_s = m.duration_s;
  c.peak_error_m = m.peak_error_m;
  c.steady_peak_error_m = m.steady_peak_error_m;
  c.rms_error_m = m.rms_error_m;
  c.steady_rms_error_m = m.steady_rms_error_m;
  c.peak_current_mA = m.max_abs_current_mA;
  c.current_total_variation_mA = m.current_total_variation_mA;
  c.steady_current_total_variation_mA = acc.steady_current_total_variation_mA();

  const LagSamples& lag = acc.lag_samples();
  const auto& t = lag.t_s;
  const std::size_t n = t.size();
  const double Ts = n > 1 ? (t.back() - t.front()) / static_cast<double>(n - 1) : 0.0;
  // Too short a window for the requested range: leave the lag undefined rather than throw.
  if (n >= 3 && Ts > 0.0 && static_cast<double>(n) - options.max_lag_s / Ts >= 3.0)
    c.phase_lag_s = phase_lag_s(t, lag.reference_m, lag.position_m, PhaseLagOptions{options.max_lag_s});
  return c;
}

double peak_error_ratio(const ComparisonMetrics& method, const ComparisonMetrics& baseline) noexcept {
  if (!(baseline.peak_error_m > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return method.peak_error_m / baseline.peak_error_m;
}

}  // namespace ehs::analysis

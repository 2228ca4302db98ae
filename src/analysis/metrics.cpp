// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/analysis/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace ehs::analysis {

void MetricsAccumulator::begin(double t_first_s, double t_last_planned_s) {
  *this = MetricsAccumulator(keep_);
  t_first_ = t_first_s;
  t_last_ = t_last_planned_s;
  t_half_ = t_first_s + 0.5 * (t_last_planned_s - t_first_s);
}

void MetricsAccumulator::sample(const sim::TraceRow& r) {
  const double e = std::abs(r.x1 - r.x1d);
  peak_ = std::max(peak_, e);
  ss_ += e * e;
  const bool steady = r.t >= t_half_;
  if (steady) {
    steady_peak_ = std::max(steady_peak_, e);
    ss_steady_ += e * e;
    ++n_steady_;
  }
  max_u_ = std::max(max_u_, std::abs(r.u));
  if (n_ > 0) {
    const double du = std::abs(r.u - u_prev_);
    tv_ += du;
    if (steady && prev_steady_) tv_steady_ += du;
  }
  if (keep_ == Keep::All || (keep_ == Keep::Steady && steady)) {
    lag_.t_s.push_back(r.t);
    lag_.reference_m.push_back(r.x1d);
    lag_.position_m.push_back(r.x1);
  }
  u_prev_ = r.u;
  prev_steady_ = steady;
  t_last_seen_ = r.t;
  ++n_;
}

TrackingMetrics MetricsAccumulator::metrics() const {
  TrackingMetrics m;
  if (n_ == 0) return m;
  m.duration_s = t_last_ - t_first_;
  m.peak_error_m = peak_;
  m.steady_peak_error_m = steady_peak_;
  m.rms_error_m = std::sqrt(ss_ / static_cast<double>(n_));
  m.steady_rms_error_m = n_steady_ ? std::sqrt(ss_steady_ / static_cast<double>(n_steady_)) : 0.0;
  m.max_abs_current_mA = max_u_;
  m.current_total_variation_mA = tv_;
  return m;
}

TrackingMetrics tracking_metrics(const std::vector<sim::TraceRow>& trace) {
  MetricsAccumulator acc;
  if (trace.empty()) return acc.metrics();
  acc.begin(trace.front().t, trace.back().t);
  for (const auto& r : trace) acc.sample(r);
  return acc.metrics();
}

}  // namespace ehs::analysis

#include "ehs/analysis/comparison.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <vector>

#include "ehs/analysis/metrics.hpp"

namespace ehs::analysis {

ComparisonMetrics comparison_metrics(const sim::RunResult& run, const ComparisonOptions& options) {
  ComparisonMetrics c;
  c.completed = run.status == sim::RunStatus::Completed;
  c.message = run.message;
  c.phase_lag_s = std::numeric_limits<double>::quiet_NaN();
  const auto& tr = run.trace;
  if (tr.empty()) return c;

  const TrackingMetrics m = tracking_metrics(tr);
  c.duration_s = m.duration_s;
  c.peak_error_m = m.peak_error_m;
  c.steady_peak_error_m = m.steady_peak_error_m;
  c.rms_error_m = m.rms_error_m;
  c.steady_rms_error_m = m.steady_rms_error_m;
  c.peak_current_mA = m.max_abs_current_mA;
  c.current_total_variation_mA = m.current_total_variation_mA;

  const double t_half = tr.front().t + 0.5 * m.duration_s;
  std::size_t first_steady = 0;
  while (first_steady < tr.size() && tr[first_steady].t < t_half) ++first_steady;
  for (std::size_t i = first_steady + 1; i < tr.size(); ++i)
    c.steady_current_total_variation_mA += std::fabs(tr[i].u - tr[i - 1].u);

  const std::size_t i0 = options.lag_on_steady_part ? first_steady : 0;
  const std::size_t n = tr.size() - i0;
  std::vector<double> t(n), r(n), y(n);
  for (std::size_t i = 0; i < n; ++i) {
    t[i] = tr[i0 + i].t;
    r[i] = tr[i0 + i].x1d;
    y[i] = tr[i0 + i].x1;
  }
  const double Ts = n > 1 ? (t.back() - t.front()) / static_cast<double>(n - 1) : 0.0;
  // Too short a window for the requested range: leave the lag undefined rather than throw.
  if (n >= 3 && Ts > 0.0 && static_cast<double>(n) - options.max_lag_s / Ts >= 3.0)
    c.phase_lag_s = phase_lag_s(t, r, y, PhaseLagOptions{options.max_lag_s});
  return c;
}

double peak_error_ratio(const ComparisonMetrics& method, const ComparisonMetrics& baseline) noexcept {
  if (!(baseline.peak_error_m > 0.0)) return std::numeric_limits<double>::quiet_NaN();
  return method.peak_error_m / baseline.peak_error_m;
}

}  // namespace ehs::analysis

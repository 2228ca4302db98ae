#include "ehs/analysis/metrics.hpp"

#include <algorithm>
#include <cmath>

namespace ehs::analysis {

TrackingMetrics tracking_metrics(const std::vector<sim::TraceRow>& trace) {
  TrackingMetrics m;
  if (trace.empty()) return m;
  const double t0 = trace.front().t;
  m.duration_s = trace.back().t - t0;
  const double t_half = t0 + 0.5 * m.duration_s;
  double ss = 0, ss_steady = 0;
  std::size_t n_steady = 0;
  for (std::size_t i = 0; i < trace.size(); ++i) {
    const auto& r = trace[i];
    const double e = std::abs(r.x1 - r.x1d);
    m.peak_error_m = std::max(m.peak_error_m, e);
    ss += e * e;
    if (r.t >= t_half) {
      m.steady_peak_error_m = std::max(m.steady_peak_error_m, e);
      ss_steady += e * e;
      ++n_steady;
    }
    m.max_abs_current_mA = std::max(m.max_abs_current_mA, std::abs(r.u));
    if (i > 0) m.current_total_variation_mA += std::abs(r.u - trace[i - 1].u);
  }
  m.rms_error_m = std::sqrt(ss / static_cast<double>(trace.size()));
  m.steady_rms_error_m = n_steady ? std::sqrt(ss_steady / static_cast<double>(n_steady)) : 0.0;
  return m;
}

}  // namespace ehs::analysis

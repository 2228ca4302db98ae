// Tracking metrics of a recorded run. "Steady" means the second half of the recorded span,
// t >= (t_first + t_last)/2 (t >= t_end/2 for a run that starts at 0).
#pragma once

#include <vector>

#include "ehs/sim/recorder.hpp"

namespace ehs::analysis {

struct TrackingMetrics {
  double peak_error_m = 0;          ///< max |x1 - x1d|
  double steady_peak_error_m = 0;   ///< max |x1 - x1d| over the second half
  double rms_error_m = 0;
  double steady_rms_error_m = 0;
  double max_abs_current_mA = 0;
  double current_total_variation_mA = 0;  ///< sum |u_k - u_{k-1}| over the recorded rows (chattering)
  double duration_s = 0;
};

[[nodiscard]] TrackingMetrics tracking_metrics(const std::vector<sim::TraceRow>& trace);

}  // namespace ehs::analysis

// SPDX-License-Identifier: BSD-3-Clause
// Tracking metrics of a recorded run. "Steady" means the second half of the recorded span,
// t >= (t_first + t_last)/2 (t >= t_end/2 for a run that starts at 0).
//
// Two ways to the same numbers: tracking_metrics() on a whole trace, or a MetricsAccumulator fed
// sample by sample as the run goes (constant memory, so that a long sampled run need not keep its
// samples). tracking_metrics() is the accumulator fed with the trace: one definition.
#pragma once

#include <cstddef>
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

/// The samples (t, x1d, x1) a phase-lag measurement needs (analysis::phase_lag_s).
struct LagSamples {
  std::vector<double> t_s, reference_m, position_m;
};

/// Tracking metrics computed as a run goes. begin(t_first, t_last) announces the span, whose second
/// half is the steady part; sample() is called once per sample in time order. When the last sample
/// fed is at t_last, metrics() equals tracking_metrics() of the same samples, bit for bit (same
/// operations in the same order). If the samples end earlier (a run stopped), spans_announced() is
/// false and the steady numbers are those of the announced steady part: feed the run again with
/// begin(t_first, last_time_s()) to get tracking_metrics() of what was run.
class MetricsAccumulator final : public sim::SampleSink {
 public:
  /// Which samples are kept for a phase lag: none, those of the steady part, or all.
  enum class Keep { None, Steady, All };
  explicit MetricsAccumulator(Keep keep = Keep::None) : keep_(keep) {}

  void begin(double t_first_s, double t_last_planned_s) override;
  void sample(const sim::TraceRow& r) override;

  [[nodiscard]] TrackingMetrics metrics() const;
  [[nodiscard]] std::size_t count() const noexcept { return n_; }
  [[nodiscard]] double last_time_s() const noexcept { return t_last_seen_; }
  /// The last sample fed is at the announced t_last (true for a completed run and for no samples).
  [[nodiscard]] bool spans_announced() const noexcept { return n_ == 0 || t_last_seen_ == t_last_; }
  /// sum |u_k - u_{k-1}| over consecutive samples both in the steady part.
  [[nodiscard]] double steady_current_total_variation_mA() const noexcept { return tv_steady_; }
  [[nodiscard]] Keep kept() const noexcept { return keep_; }
  [[nodiscard]] const LagSamples& lag_samples() const noexcept { return lag_; }

 private:
  Keep keep_;
  double t_first_ = 0, t_last_ = 0, t_half_ = 0;
  std::size_t n_ = 0, n_steady_ = 0;
  double t_last_seen_ = 0, u_prev_ = 0;
  bool prev_steady_ = false;
  double peak_ = 0, steady_peak_ = 0, ss_ = 0, ss_steady_ = 0, max_u_ = 0, tv_ = 0, tv_steady_ = 0;
  LagSamples lag_;
};

}  // namespace ehs::analysis

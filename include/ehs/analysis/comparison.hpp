// SPDX-License-Identifier: BSD-3-Clause
// Per-run comparison metrics for a controller comparison (Table II of the paper and beyond):
// peak error, steady peak error, RMS error, phase lag, peak current and the total variation of
// the current (chattering), from one recorded run. "Steady" is the second half of the run,
// t >= t0 + duration/2, as in tracking_metrics(). The phase lag is measured by phase_lag_s() on the
// steady part of the trace (x1 against x1d), so that start-up transients do not bias it.
// A plain struct: the CLI (`ehs compare`) formats it as Markdown / JSON.
#pragma once

#include <string>

#include "ehs/analysis/metrics.hpp"
#include "ehs/analysis/phase_lag.hpp"
#include "ehs/sim/recorder.hpp"

namespace ehs::analysis {

struct ComparisonOptions {
  double max_lag_s = 0.5;   ///< search range of the phase lag, see PhaseLagOptions
  bool lag_on_steady_part = true;  ///< measure the lag on t >= t0 + duration/2 (else the whole run)
};

struct ComparisonMetrics {
  bool completed = false;              ///< the run reached its end (RunStatus::Completed)
  std::string message;                 ///< the run's message if it did not
  double duration_s = 0;
  double peak_error_m = 0;             ///< max |x1 - x1d|
  double steady_peak_error_m = 0;      ///< max |x1 - x1d| over the steady part
  double rms_error_m = 0;
  double steady_rms_error_m = 0;
  double phase_lag_s = 0;              ///< NaN if not defined (constant reference, peak at range edge)
  double peak_current_mA = 0;          ///< max |u|
  double current_total_variation_mA = 0;         ///< sum |u_k - u_{k-1}| over the run
  double steady_current_total_variation_mA = 0;  ///< the same over the steady part
};

/// Metrics of one run. An empty trace gives all zeros (and phase lag NaN). Throws
/// std::invalid_argument only if the trace is not uniformly sampled (see phase_lag_s()).
[[nodiscard]] ComparisonMetrics comparison_metrics(const sim::RunResult& run,
                                                   const ComparisonOptions& options = {});

/// The same metrics from a run's MetricsAccumulator fed with every sample (kept(): Keep::Steady
/// when options.lag_on_steady_part, else Keep::All; otherwise std::invalid_argument) and
/// whether the run completed. comparison_metrics(run) is this with the run's trace fed to it.
[[nodiscard]] ComparisonMetrics comparison_metrics(const MetricsAccumulator& acc, bool completed,
                                                   const std::string& message, const ComparisonOptions& options = {});

/// peak error of `method` / peak error of `baseline` (the paper's Table II: 0.39 / 1.11 = 0.35).
/// NaN if the baseline's peak error is zero.
[[nodiscard]] double peak_error_ratio(const ComparisonMetrics& method, const ComparisonMetrics& baseline) noexcept;

}  // namespace ehs::analysis

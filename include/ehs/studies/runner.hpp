// SPDX-License-Identifier: BSD-3-Clause
// Runs a resolved scenario and turns the result into the files of a run directory.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ehs/analysis/comparison.hpp"
#include "ehs/analysis/metrics.hpp"
#include "ehs/results/output.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/sim/recorder.hpp"

namespace ehs::studies {

struct RunOptions {
  /// Also compute outcome.comparison (phase lag, steady current variation): keeps the steady
  /// part's (t, x1d, x1) at sample resolution during the run.
  bool comparison = false;
  analysis::ComparisonOptions comparison_options;
  /// A sampled run that stops early is simulated a second time so that its metrics' steady part
  /// is the second half of what was run. false: not (the steady numbers then cover the part of
  /// the planned second half that was reached), for callers that drop a stopped run's metrics.
  bool exact_metrics_if_stopped = true;
  /// false: a sampled run keeps no trace (result.trace empty) and skips the true normal form per
  /// sample (for callers that need the metrics only, e.g. ehs montecarlo without --traces).
  bool keep_trace = true;
  /// Continuous mode: format trace.csv on a second thread while the run goes (RunOutcome::trace_csv;
  /// run_files() then writes that text), for traces of up to 1e5 rows (the text is held until it is
  /// written; longer ones are formatted as they are written). Sampled mode: no effect.
  bool format_trace_csv = false;
};

struct RunOutcome {
  /// result.trace holds the rows trace.csv gets: every output interval (sim.output_interval_s),
  /// in a sampled run every k-th sample (k = output interval / sample time).
  sim::RunResult result;
  /// Over every sample of the run (sampled: every controller step), computed as the run went.
  analysis::TrackingMetrics metrics;
  double wall_time_s = 0.0;
  analysis::ComparisonMetrics comparison;  ///< with RunOptions::comparison only
  /// With RunOptions::format_trace_csv in continuous mode: trace.csv's text (results::trace_csv(result.trace)).
  std::string trace_csv;
  /// The pre-flight check's verdict along this run (studies::run_check_verdict), if the caller made
  /// one: metrics.json's "check_verdict" (left out if empty).
  std::string check_verdict;
};

/// Simulates the scenario (continuous or sampled, by sim.mode). Throws scenario::ScenarioError on settings
/// the simulator refuses; divergence is reported in result.status, not thrown. A sampled run keeps
/// only the trace rows and streams every sample into the metrics (memory does not grow with the
/// duration when the trace is decimated); a run that stops early is simulated a second time
/// (deterministic) so that its "steady" part is the second half of what was run, as in
/// analysis::tracking_metrics().
[[nodiscard]] RunOutcome run_scenario(const scenario::Scenario& s, const RunOptions& options = {});

/// trace.csv, trace.columns.json, metrics.json and scenario.toml of a completed run, under
/// `prefix` (e.g. "" or "fig1/"). trace.csv is formatted while it is written; the files own
/// what they need (a copy of the trace rows), so `o` may go before they are written.
[[nodiscard]] std::vector<results::OutputFile> run_files(const scenario::Scenario& s, const RunOutcome& o, const std::string& prefix = "");
/// The same, taking the trace rows out of `o` instead of copying them.
[[nodiscard]] std::vector<results::OutputFile> run_files(const scenario::Scenario& s, RunOutcome&& o, const std::string& prefix = "");

}  // namespace ehs::studies

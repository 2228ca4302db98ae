// SPDX-License-Identifier: BSD-3-Clause
// Monte Carlo over the uncertainty box of a scenario file (docs/design-tools.md): draw i of the
// box (studies/design.hpp) is a list of --set overrides; each is run with studies::run_scenario on one of T
// threads. Draw i's random numbers depend only on (seed, i), so the results are identical for any
// thread count, and every row replays exactly with `ehs run FILE --set ...`.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ehs/analysis/metrics.hpp"
#include "ehs/studies/design.hpp"
#include "ehs/results/output.hpp"

namespace ehs::studies {

enum class DrawOutcome { Ok, Diverged, Refused };
[[nodiscard]] const char* outcome_name(DrawOutcome o) noexcept;

struct DrawResult {
  std::uint64_t index = 0;
  std::vector<double> values;  ///< per box range
  DrawOutcome outcome = DrawOutcome::Ok;
  std::string message;         ///< why diverged / refused
  analysis::TrackingMetrics metrics;
  std::vector<sim::TraceRow> trace;  ///< only when traces are kept
};

struct MonteCarloOptions {
  std::size_t runs = 100;
  std::uint64_t seed = 1;
  unsigned threads = 1;
  bool keep_traces = false;
  /// Called from the calling thread about every 0.2 s and at the end: (done, total).
  std::function<void(std::size_t, std::size_t)> progress;
};

struct MonteCarloResult {
  std::string file;
  std::vector<scenario::Override> base_overrides;  ///< the --set of the study itself (part of every replay line)
  McBox box;
  std::vector<DrawResult> draws;
  DrawResult nominal;                    ///< the scenario as given (no draw)
  double wall_time_s = 0.0;
  unsigned threads = 1;
};

/// Runs the study. Throws scenario::ScenarioError if the scenario or its [montecarlo] table is invalid.
[[nodiscard]] MonteCarloResult run_montecarlo(const std::string& file, const std::vector<scenario::Override>& base_overrides,
                                              const MonteCarloOptions& o);

/// The study of a scenario given as TOML text (`origin` names it in messages and is the result's
/// file), limited to draws first .. first + o.runs - 1 (draws[k].index = first + k), with the
/// nominal run only if `with_nominal`. Each draw equals run_montecarlo's draw of the same index
/// (its numbers depend only on (seed, index)), so a study split into parts, e.g. over the machines
/// of a cluster, gathers to the same draws. o.progress is not called. Throws scenario::ScenarioError.
[[nodiscard]] MonteCarloResult run_montecarlo_text(const std::string& text, const std::string& origin,
                                                   const std::vector<scenario::Override>& base_overrides,
                                                   const MonteCarloOptions& o, std::uint64_t first = 0,
                                                   bool with_nominal = true);

/// The overrides that replay draw d (base overrides first).
[[nodiscard]] std::vector<scenario::Override> draw_overrides(const MonteCarloResult& r, const DrawResult& d);

/// runs.csv, summary.json, summary.md (and traces/draw_N.csv when kept).
[[nodiscard]] std::vector<results::OutputFile> montecarlo_files(const MonteCarloResult& r);

/// Percentile (linear interpolation between order statistics, as numpy's default) of v; NaN if empty.
[[nodiscard]] double percentile(std::vector<double> v, double q);

}  // namespace ehs::studies

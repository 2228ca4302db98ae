// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/studies/runner.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <stdexcept>

#include "ehs/results/trace_columns.hpp"
#include "ehs/results/trace_formatter.hpp"
#include "ehs/sim/continuous_loop.hpp"
#include "ehs/sim/sampled_loop.hpp"

namespace ehs::studies {

namespace {

// Feeds a run into an accumulator with a span fixed beforehand (the second pass of a run that
// stopped early), whatever span the loop announces.
class FixedSpan final : public sim::SampleSink {
 public:
  FixedSpan(analysis::MetricsAccumulator& acc, double t_first_s, double t_last_s)
      : acc_(acc), t_first_(t_first_s), t_last_(t_last_s) {}
  void begin(double, double) override { acc_.begin(t_first_, t_last_); }
  void sample(const sim::TraceRow& r) override { acc_.sample(r); }

 private:
  analysis::MetricsAccumulator& acc_;
  double t_first_, t_last_;
};

}  // namespace

RunOutcome run_scenario(const scenario::Scenario& s, const RunOptions& options) {
  using Keep = analysis::MetricsAccumulator::Keep;
  const Keep keep = !options.comparison                                 ? Keep::None
                    : options.comparison_options.lag_on_steady_part ? Keep::Steady
                                                                    : Keep::All;
  analysis::MetricsAccumulator acc(keep);
  RunOutcome o;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    switch (s.sim.mode) {
      case scenario::SimMode::Continuous: {
        // Recorded at the output interval: the trace is the rows trace.csv gets, and the metrics' samples.
        // The text is held until it is written: up to kMaxRowsFormattedAhead rows (about 20 MB),
        // longer traces are formatted while they are written, as without the option.
        constexpr double kMaxRowsFormattedAhead = 1e5;
        std::optional<results::TraceCsvFormatter> csv;
        if (options.format_trace_csv && s.sim.run.output_rows() <= kMaxRowsFormattedAhead) {
          csv.emplace(results::trace_column_count(s));
        }
        o.result = sim::simulate_continuous(scenario::continuous_spec(s), scenario::continuous_sim(s), csv ? &*csv : nullptr);
        if (csv) o.trace_csv = csv->finish();
        const auto& tr = o.result.trace;
        if (!tr.empty()) {
          acc.begin(tr.front().t, tr.back().t);
          for (const auto& r : tr) acc.sample(r);
        }
        break;
      }
      case scenario::SimMode::Sampled: {
        const sim::SampledLoopSpec spec = scenario::sampled_spec(s);
        const auto controller = scenario::make_controller(s);
        // trace.csv keeps every k-th sample (k = output interval / Ts, whole by validate()).
        const auto every = static_cast<std::size_t>(
            std::max(1LL, std::llround(s.sim.run.output_interval_s / controller->sample_time_s())));
        o.result = sim::simulate_sampled(spec, *controller, {every, &acc, options.keep_trace});
        if (!acc.spans_announced() && options.exact_metrics_if_stopped) {
          // Stopped early: the steady part is the second half of what was run. Same run again
          // (same seed, same controller settings: bit for bit), fed with that span, nothing kept.
          analysis::MetricsAccumulator again(keep);
          FixedSpan span(again, 0.0, acc.last_time_s());
          const auto fresh = scenario::make_controller(s);
          (void)sim::simulate_sampled(spec, *fresh, {0, &span, false});
          acc = std::move(again);
        }
        break;
      }
    }
  } catch (const std::invalid_argument& e) {
    throw scenario::ScenarioError(s.name + ": " + e.what());
  }
  o.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.metrics = acc.metrics();
  if (options.comparison) {
    o.comparison = analysis::comparison_metrics(acc, o.result.status == sim::RunStatus::Completed, o.result.message,
                                                options.comparison_options);
  }
  return o;
}

namespace {

// trace.csv from `csv` if the run formatted it already (RunOptions::format_trace_csv), else from `trace`.
std::vector<results::OutputFile> files_of(const scenario::Scenario& s, const RunOutcome& o,
                                 std::shared_ptr<const std::vector<sim::TraceRow>> trace, std::string csv,
                                 const std::string& prefix) {
  std::vector<results::OutputFile> files;
  if (!csv.empty()) {
    files.emplace_back(prefix + "trace.csv", std::move(csv));
  } else {
    files.emplace_back(prefix + "trace.csv",
                       std::function<void(results::ByteSink&)>(
                           [trace, n = results::trace_column_count(s)](results::ByteSink& out) { results::write_trace_csv(*trace, out, n); }));
  }
  files.emplace_back(prefix + "trace.columns.json", results::trace_columns_json(s));
  results::JsonObject metrics = results::metrics_json(o.metrics, o.result.stats, s, o.wall_time_s);
  if (!o.check_verdict.empty()) metrics.strings.emplace_back("check_verdict", o.check_verdict);
  files.emplace_back(prefix + "metrics.json", metrics.dump());
  files.emplace_back(prefix + "scenario.toml", to_toml(s));
  return files;
}

}  // namespace

std::vector<results::OutputFile> run_files(const scenario::Scenario& s, const RunOutcome& o, const std::string& prefix) {
  return files_of(s, o, std::make_shared<const std::vector<sim::TraceRow>>(o.result.trace), o.trace_csv, prefix);
}

std::vector<results::OutputFile> run_files(const scenario::Scenario& s, RunOutcome&& o, const std::string& prefix) {
  auto trace = std::make_shared<const std::vector<sim::TraceRow>>(std::move(o.result.trace));
  std::string csv = std::move(o.trace_csv);
  return files_of(s, o, std::move(trace), std::move(csv), prefix);
}

}  // namespace ehs::studies

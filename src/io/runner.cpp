#include "ehs/io/runner.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "ehs/sim/continuous_loop.hpp"
#include "ehs/sim/sampled_loop.hpp"

namespace ehs::io {

RunOutcome run_scenario(const Scenario& s) {
  RunOutcome o;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    switch (s.sim.mode) {
      case SimMode::Continuous: o.result = sim::simulate_continuous(continuous_spec(s), continuous_sim(s)); break;
      case SimMode::Sampled: {
        const auto controller = make_controller(s);
        o.result = sim::simulate_sampled(sampled_spec(s), *controller);
        break;
      }
    }
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.name + ": " + e.what());
  }
  o.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.metrics = analysis::tracking_metrics(o.result.trace);
  return o;
}

std::vector<OutputFile> run_files(const Scenario& s, const RunOutcome& o, const std::string& prefix) {
  // A sampled run records every sample; trace.csv keeps every k-th (k = output interval / Ts,
  // whole by validate()). The metrics were computed on every sample.
  std::vector<sim::TraceRow> rows;
  const std::vector<sim::TraceRow>* trace = &o.result.trace;
  if (s.sim.mode == SimMode::Sampled) {
    const auto k = static_cast<std::size_t>(std::llround(s.sim.run.output_interval_s / s.axis.sample_time_s));
    if (k > 1) {
      for (std::size_t i = 0; i < o.result.trace.size(); i += k) rows.push_back(o.result.trace[i]);
      trace = &rows;
    }
  }
  return {{prefix + "trace.csv", trace_csv(*trace)},
          {prefix + "metrics.json", metrics_json(o.metrics, o.result.stats, s.name, o.wall_time_s).dump()},
          {prefix + "scenario.toml", to_toml(s)}};
}

}  // namespace ehs::io

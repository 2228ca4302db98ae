#include "ehs/io/runner.hpp"

#include <chrono>
#include <stdexcept>

#include "ehs/sim/continuous_loop.hpp"

namespace ehs::io {

RunOutcome run_scenario(const Scenario& s) {
  RunOutcome o;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    switch (s.mode) {
      case SimMode::Continuous: o.result = sim::simulate_continuous(continuous_spec(s), s.sim); break;
      case SimMode::Sampled: throw ScenarioError("sim.mode = \"sampled\" is not available in this build yet");
    }
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.name + ": " + e.what());
  }
  o.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  o.metrics = analysis::tracking_metrics(o.result.trace);
  return o;
}

std::vector<OutputFile> run_files(const Scenario& s, const RunOutcome& o, const std::string& prefix) {
  return {{prefix + "trace.csv", trace_csv(o.result.trace)},
          {prefix + "metrics.json", metrics_json(o.metrics, o.result.stats, s.name, o.wall_time_s).dump()},
          {prefix + "scenario.toml", to_toml(s)}};
}

}  // namespace ehs::io

#include "ehs/io/runner.hpp"

#include <chrono>
#include <cmath>
#include <memory>
#include <stdexcept>

#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"
#include "ehs/sim/continuous_loop.hpp"
#include "ehs/sim/sampled_loop.hpp"

namespace ehs::io {

std::unique_ptr<rt::AxisController> make_controller(const Scenario& s) {
  if (auto e = s.validate(); !e.empty()) throw ScenarioError(s.name + ": " + e);
  switch (s.controller_type) {
    case ControllerType::Proposed:
      return std::make_unique<rt::HgesoBacksteppingController>(proposed_controller_params(s));
    case ControllerType::Backstepping:
    case ControllerType::Backstepping1kHz:
    case ControllerType::BacksteppingTuned:
      return std::make_unique<rt::ConventionalBackstepping>(backstepping_params(s));
    case ControllerType::Pid: return std::make_unique<rt::PidController>(pid_params(s));
    case ControllerType::Ladrc: return std::make_unique<rt::LadrcController>(ladrc_params(s));
  }
  throw ScenarioError("controller.type: unknown controller");
}

RunOutcome run_scenario(const Scenario& s) {
  RunOutcome o;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    switch (s.mode) {
      case SimMode::Continuous: o.result = sim::simulate_continuous(continuous_spec(s), s.sim); break;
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
  if (s.mode == SimMode::Sampled) {
    const auto k = static_cast<std::size_t>(std::llround(s.sim.output_interval_s / s.sampled.sample_time_s));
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

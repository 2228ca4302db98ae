// Runs a resolved scenario and turns the result into the files of a run directory.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ehs/analysis/metrics.hpp"
#include "ehs/io/output.hpp"
#include "ehs/io/scenario.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/sim/recorder.hpp"

namespace ehs::io {

struct RunOutcome {
  sim::RunResult result;
  analysis::TrackingMetrics metrics;
  double wall_time_s = 0.0;
};

/// Simulates the scenario (continuous or sampled, by sim.mode). Throws ScenarioError on settings
/// the simulator refuses; divergence is reported in result.status, not thrown.
[[nodiscard]] RunOutcome run_scenario(const Scenario& s);

/// trace.csv, metrics.json and scenario.toml of a completed run, under `prefix` (e.g. "" or "fig1/").
[[nodiscard]] std::vector<OutputFile> run_files(const Scenario& s, const RunOutcome& o, const std::string& prefix = "");

}  // namespace ehs::io

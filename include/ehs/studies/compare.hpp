// SPDX-License-Identifier: BSD-3-Clause
// One scenario run with several controllers, and its report (comparison.md, comparison.json):
// what `ehs compare` and, for scenarios with compare.controllers, `ehs reproduce` write.
// Every controller sees the same scenario: the same plant, sensors, seed and reference; only
// controller.type changes. A controller whose run stops early is a result, not an error: its row
// says so and the others are still reported.
#pragma once

#include <string>
#include <vector>

#include "ehs/analysis/comparison.hpp"
#include "ehs/results/output.hpp"
#include "ehs/studies/runner.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::studies {

struct ComparedRun {
  scenario::Scenario scenario;  ///< the scenario as run (controller.type set)
  RunOutcome outcome;
  analysis::ComparisonMetrics metrics;
};

/// Runs `s` once per controller. Throws scenario::ScenarioError if the scenario is not sampled
/// (baselines are sampled controllers) or a controller's settings are invalid.
[[nodiscard]] std::vector<ComparedRun> compare_controllers(const scenario::Scenario& s, const std::vector<std::string>& types);

[[nodiscard]] std::string comparison_markdown(const scenario::Scenario& s, const std::vector<ComparedRun>& runs);
[[nodiscard]] std::string comparison_json(const scenario::Scenario& s, const std::vector<ComparedRun>& runs);

/// comparison.md, comparison.json and `<controller>/{trace.csv, metrics.json, scenario.toml}`, under prefix.
[[nodiscard]] std::vector<results::OutputFile> comparison_files(const scenario::Scenario& s, const std::vector<ComparedRun>& runs,
                                                       const std::string& prefix = "");

}  // namespace ehs::studies

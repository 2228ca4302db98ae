// SPDX-License-Identifier: BSD-3-Clause
// Design tools on scenarios (docs/design-tools.md): the uncertainty box of the [montecarlo]
// table, draws from it as --set overrides, and the pre-flight check of a scenario
// (analysis::check_sampled_loop) with its worst case over the box.
//
// [montecarlo] is read from the scenario file here (the scenario loader skips that table):
//
//   [montecarlo]
//   default_relative = 0.2   # uniform +-20 % on every plant parameter (uncertainty.*, i.e. the
//                            # simulated plant; the controller keeps the nominal values), on
//                            # load.value_N and on friction.fv/fc/fs/cs; 0 = no defaults
//   [montecarlo.ranges]      # per key; replaces the default of the same key
//   "uncertainty.Ap" = { distribution = "uniform", relative = 0.1 }
//   "load.value_N"   = { distribution = "normal", absolute = 100.0, center = 1000.0 }
//
// uniform: center + w (2 u - 1); normal: center + w n (w = the standard deviation). relative:
// w = relative * |center| for ordinary keys; for uncertainty.* keys (themselves relative
// deviations of the plant parameter from nominal) w = relative and the center defaults to 0,
// the nominal plant. Other keys' center defaults to the scenario's value.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ehs/analysis/sampled_check.hpp"
#include "ehs/results/output.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::studies {

enum class Distribution { Uniform, Normal };

struct McRange {
  std::string key;
  Distribution distribution = Distribution::Uniform;
  double center = 0.0;
  double width = 0.0;  ///< uniform half-width or normal standard deviation, in the key's unit
};

struct McBox {
  std::vector<McRange> ranges;
};

/// The box of the scenario file at `path` (its [montecarlo] table, or the defaults), with the
/// centers taken from the scenario `s` (the file with the overrides applied). Throws scenario::ScenarioError.
[[nodiscard]] McBox load_montecarlo_box(const std::string& path, const scenario::Scenario& s);
/// The same from TOML text.
[[nodiscard]] McBox parse_montecarlo_box(const std::string& toml_text, const std::string& origin, const scenario::Scenario& s);

/// The value of a scenario key in s (as a number). Throws scenario::ScenarioError if it is not numeric.
[[nodiscard]] double scenario_number(const scenario::Scenario& s, const std::string& key);

/// A value printed so that parsing it gives the same double (shortest round trip).
[[nodiscard]] std::string exact(double v);

/// Draw i of the box: its random numbers depend only on (seed, i). values[j] is ranges[j]'s value.
[[nodiscard]] std::vector<double> draw_values(const McBox& box, std::uint64_t seed, std::uint64_t i);
[[nodiscard]] std::vector<scenario::Override> as_overrides(const McBox& box, const std::vector<double>& values);

/// `ehs run FILE --set k=v ... --out DIR` for the overrides (shell-quoted where needed).
/// `s` as one POSIX shell word (quoted only if it needs it), for the replay lines the studies print.
[[nodiscard]] std::string shell_quote(const std::string& s);
[[nodiscard]] std::string replay_line(const std::string& file, const std::vector<scenario::Override>& overrides,
                                      const std::string& out_dir);

/// Bounds of the check's options (scenario::ScenarioError beyond them): samples per window, random points.
inline constexpr std::size_t kMaxCheckWindow = 1000;
inline constexpr std::size_t kMaxRandomPoints = 100000;

/// The check of a scenario (sim.mode = "sampled", controller.type = "proposed"; else scenario::ScenarioError).
/// It runs under the scenario's sim.max_wall_time_s (analysis::CheckBudgetSpent when spent).
[[nodiscard]] analysis::SampledCheckReport check_scenario(const scenario::Scenario& s, const analysis::SampledCheckOptions& o = {});
/// The verdict only (radius, current, rules; no margins), on the trajectory of a completed run.
[[nodiscard]] analysis::SampledCheckReport quick_check(const scenario::Scenario& s, const sim::RunResult& run);

struct WorstCase {
  analysis::SampledCheckReport worst;
  std::string worst_label;           ///< "uncertainty.Ap=-0.2, ..." (the deviating keys)
  std::vector<scenario::Override> worst_overrides;
  std::string replay;                ///< ehs check FILE --set ... of the worst point
  std::vector<std::string> vertex_keys;
  std::size_t vertices = 0, random_points = 0, points_evaluated = 0;
};
/// Searches the box of the file: one-at-a-time screening of each key at its two ends, the
/// vertices of the box over the (up to 5) most influential keys, and `random_points` seeded
/// uniform points of the whole box; the worst is the largest spectral radius (a stopped
/// trajectory counts as infinite), checked again with margins. The whole search runs under the
/// file's sim.max_wall_time_s (analysis::CheckBudgetSpent when spent); random_points <= kMaxRandomPoints.
[[nodiscard]] WorstCase worst_case_check(const std::string& path, const std::vector<scenario::Override>& overrides,
                                         std::size_t random_points, std::uint64_t seed);

/// The check report as JSON (with the worst case if given).
[[nodiscard]] std::string check_json(const scenario::Scenario& s, const analysis::SampledCheckReport& r,
                                     const WorstCase* worst = nullptr);

/// For `ehs run`: the quick check's verdict of a sampled proposed scenario ("" when the check does
/// not apply: continuous mode or a baseline controller); `warning` is set when it is not stable.
[[nodiscard]] std::string run_check_verdict(const scenario::Scenario& s, const sim::RunResult& run, std::string& warning);

}  // namespace ehs::studies

// SPDX-License-Identifier: BSD-3-Clause
// `ehs effects`: which of a real axis's effects matter for a design (docs/fidelity.md). The
// scenario's controllers run on the two-chamber plant in the paper's limit (the base: double rod
// as the scenario's plant says, critically lapped, ideal spool, no air or hoses, volumes frozen at
// mid-stroke), then with each effect switched on alone, then with all of them together. Every run
// is the scenario with --set overrides: each row of the table replays with `ehs run`.
#pragma once

#include <string>
#include <vector>

#include "ehs/studies/compare.hpp"
#include "ehs/results/output.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::studies {

/// One effect: a name, what it is, and the overrides that switch it on (on top of the base).
struct Effect {
  std::string name;
  std::string what;
  std::vector<scenario::Override> overrides;
};

/// The base (the paper's limit on the two-chamber plant) as overrides.
[[nodiscard]] std::vector<scenario::Override> effects_base();
/// The effects, in table order; the last is every effect together ("all").
[[nodiscard]] std::vector<Effect> effects_list();

struct EffectRow {
  Effect effect;
  std::vector<ComparedRun> runs;  ///< one per controller, in the order asked
};

struct EffectsResult {
  std::string scenario_file;
  std::vector<std::string> controllers;
  std::vector<EffectRow> rows;  ///< the base first, then effects_list()
};

/// Runs the study on the scenario file (with the caller's overrides applied before the base and
/// each effect's). Throws scenario::ScenarioError on bad input. `progress(done, total)` after each run.
[[nodiscard]] EffectsResult run_effects(const std::string& file, const std::vector<scenario::Override>& overrides,
                                        const std::vector<std::string>& controllers,
                                        const std::function<void(std::size_t, std::size_t)>& progress = {});

/// effects.md, effects.csv (RFC 4180), effects.json.
[[nodiscard]] std::vector<results::OutputFile> effects_files(const EffectsResult& r);

}  // namespace ehs::studies

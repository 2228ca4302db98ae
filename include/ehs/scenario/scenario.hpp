// SPDX-License-Identifier: BSD-3-Clause
// Scenario files: one TOML file describes one run. The keys are the described fields of the
// schema (schema.hpp): each parameter struct describes its own fields once, and that one
// description drives the loader, the --set overrides, the resolved-scenario writer, validation
// and the key reference (`ehs keys`, docs/scenario-keys.md). Unknown keys and sections are errors
// that suggest the nearest valid key.
#pragma once

#include <string>
#include <vector>

#include "ehs/config/key_reader.hpp"
#include "ehs/scenario/controllers.hpp"
#include "ehs/scenario/schema.hpp"
#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"
#include "ehs/rt/sample_guard.hpp"
#include "ehs/sim/continuous_loop.hpp"
#include "ehs/sim/sampled_loop.hpp"

namespace ehs::scenario {

// ---- reading (scenario_toml.cpp) and writing (scenario_keys.cpp)

/// One `--set KEY=VALUE` override, applied after the file.
struct Override {
  std::string key;
  std::string value;
};
/// Parses "KEY=VALUE"; throws ScenarioError if there is no '='.
[[nodiscard]] Override parse_override(const std::string& text);
/// The overrides as the given values of a description whose keys `known` names, located at
/// "--set" (a later one of the same key wins): an unknown key is refused naming the nearest
/// (config::ConfigError), a value that is not one TOML value unless its key takes a choice or a
/// text (ScenarioError). The scenario's --set, and other tables' (ehs excite's [excitation]).
[[nodiscard]] config::GivenValues given_overrides(const std::vector<Override>& overrides,
                                                  const config::KnownNames& known);

/// The name of `names` nearest to `s` by edit distance (case-insensitive), for "did you mean".
struct NearestName {
  std::string name;
  std::size_t distance = 0;
};
[[nodiscard]] NearestName nearest_name(const std::string& s, const std::vector<std::string>& names);

/// Loads a scenario file and applies overrides; validates the result. Throws ScenarioError.
[[nodiscard]] Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides = {});
/// The same from TOML text (`origin` names it in messages).
[[nodiscard]] Scenario parse_scenario(const std::string& toml_text, const std::string& origin,
                                      const std::vector<Override>& overrides = {});
/// Applies overrides to a loaded scenario and validates it (what `--set` does, without parsing
/// the file again). Throws ScenarioError.
void apply_overrides(Scenario& s, const std::vector<Override>& overrides);

/// Top-level tables of a scenario file that other loaders own (the loader skips them).
inline constexpr const char* kForeignSections[] = {"montecarlo", "excitation"};  // excitation: ehs excite (identify/excitation.hpp)

/// The fully resolved scenario as TOML; parse_scenario() of it gives the same Scenario.
[[nodiscard]] std::string to_toml(const Scenario& s);

/// One settable key, as described.
struct KeyInfo {
  std::string key;
  std::string unit;
  std::string rule;
  std::string meaning;
  std::string default_value;
  std::string kind;  ///< number, integer, boolean, choice, text
  // The rule as data (numbers and integers: the range; choices: the names; text: its rule).
  double lo = 0, hi = 0;
  bool lo_closed = true, hi_closed = true, allow_inf = false;
  std::vector<std::string> choices;
  std::string text_rule;  ///< text: "any", "file_name" or "list"
};
/// Every key, in description order, with the defaults of a default Scenario.
[[nodiscard]] std::vector<KeyInfo> scenario_keys();
/// Markdown reference of all keys (docs/scenario-keys.md is this text).
[[nodiscard]] std::string keys_markdown();
/// The same as JSON: an array of objects with every KeyInfo field (for tools and tests).
/// docs/input-rules.md: every key with its rule, a value that breaks it and the message that gives
/// (obtained by loading it), plus the rules between settings (input_rules.cpp).
[[nodiscard]] std::string input_rules_markdown();

// ---- assembly: simulator and controller settings of a scenario (assembly.cpp)

/// The continuous closed-loop specification of a scenario (uncertainty applied to the plant).
[[nodiscard]] sim::ContinuousLoopSpec continuous_spec(const Scenario& s);
/// The continuous simulation settings (the run settings with the axis stroke).
[[nodiscard]] sim::ContinuousSimParams continuous_sim(const Scenario& s);
/// The sampled-data loop specification of a scenario (the controller is made separately).
[[nodiscard]] sim::SampledLoopSpec sampled_spec(const Scenario& s);
/// The parameters of the sampled proposed controller (HGESO + (55)) of a scenario.
[[nodiscard]] rt::HgesoControllerParams proposed_controller_params(const Scenario& s);
/// The parameters of the baseline (72) as the scenario gives them (the registry rows
/// backstepping_1khz / backstepping_tuned apply rt::sampled_1khz_variant / rt::tuned_1khz_variant).
[[nodiscard]] rt::ConventionalBacksteppingParams backstepping_params(const Scenario& s);
[[nodiscard]] rt::PidControllerParams pid_params(const Scenario& s);
[[nodiscard]] rt::LadrcControllerParams ladrc_params(const Scenario& s);
/// The fault policy shared by every sampled controller of the scenario.
[[nodiscard]] rt::SampleGuardParams guard_params(const Scenario& s);

}  // namespace ehs::scenario

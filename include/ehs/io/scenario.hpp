// Scenario files: one TOML file describes one run (plant, friction, load, uncertainty,
// observer, controller, reference, simulation). Keys use the paper's symbols where it has one
// (plant.m, plant.beta_e, controller.k1, observer.l1, ...), SI units, current in mA.
//
// One table of field descriptions (name, unit, rule, meaning) drives the file loader, the
// --set overrides, the resolved-scenario writer and the key reference (`ehs keys`), so there is
// no second hand-kept list. Unknown keys are errors that suggest the nearest valid key.
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/backstepping.hpp"
#include "ehs/rt/hgeso.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/sim/continuous_loop.hpp"
#include "ehs/sim/true_plant.hpp"

namespace ehs::io {

/// Bad input: the message names the setting and the rule. The CLI maps it to exit code 2.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class SimMode { Continuous, Sampled };
enum class ObserverDesign { Bandwidth, Gains };

struct Scenario {
  std::string name = "scenario";
  std::string description;
  model::PlantParams plant;
  sim::FrictionParams friction;
  sim::LoadParams load;
  sim::Uncertainty uncertainty;
  ObserverDesign observer_design = ObserverDesign::Bandwidth;
  double observer_bandwidth_rad_s = 5000.0;
  rt::HgesoGains observer_gains;  ///< used when observer_design == Gains
  rt::BacksteppingGains controller;
  rt::ReferenceParams reference;
  SimMode mode = SimMode::Continuous;
  sim::ContinuousSimParams sim;

  /// The observer gains actually used (from the bandwidth or as given).
  [[nodiscard]] rt::HgesoGains resolved_observer() const;
  /// Empty if every part is valid, else the first problem (setting and rule).
  [[nodiscard]] std::string validate() const;
};

/// One `--set KEY=VALUE` override, applied after the file.
struct Override {
  std::string key;
  std::string value;
};
/// Parses "KEY=VALUE"; throws ScenarioError if there is no '='.
[[nodiscard]] Override parse_override(const std::string& text);

/// Loads a scenario file and applies overrides; validates the result. Throws ScenarioError.
[[nodiscard]] Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides = {});
/// The same from TOML text (`origin` names it in messages).
[[nodiscard]] Scenario parse_scenario(const std::string& toml_text, const std::string& origin,
                                      const std::vector<Override>& overrides = {});

/// The fully resolved scenario as TOML; parse_scenario() of it gives the same Scenario.
[[nodiscard]] std::string to_toml(const Scenario& s);

/// One settable key, as documented.
struct KeyInfo {
  std::string key;
  std::string unit;
  std::string rule;
  std::string meaning;
  std::string default_value;
};
[[nodiscard]] std::vector<KeyInfo> scenario_keys();
/// Markdown reference of all keys (docs/scenario-keys.md is this text).
[[nodiscard]] std::string keys_markdown();

/// The continuous closed-loop specification of a scenario (uncertainty applied to the plant).
[[nodiscard]] sim::ContinuousLoopSpec continuous_spec(const Scenario& s);

}  // namespace ehs::io

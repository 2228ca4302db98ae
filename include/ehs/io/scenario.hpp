// Scenario files: one TOML file describes one run (plant, friction, load, uncertainty,
// observer, controller, reference, simulation). Keys use the paper's symbols where it has one
// (plant.m, plant.beta_e, controller.k1, observer.l1, ...), SI units, current in mA.
//
// One table of field descriptions (name, unit, rule, meaning) drives the file loader, the
// --set overrides, the resolved-scenario writer and the key reference (`ehs keys`), so there is
// no second hand-kept list. Unknown keys are errors that suggest the nearest valid key.
#pragma once

#include <cstdint>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/backstepping.hpp"
#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/hgeso.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/sim/continuous_loop.hpp"
#include "ehs/sim/sampled_loop.hpp"
#include "ehs/sim/sensors.hpp"
#include "ehs/sim/true_plant.hpp"

namespace ehs::io {

/// Bad input: the message names the setting and the rule. The CLI maps it to exit code 2.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class SimMode { Continuous, Sampled };
enum class ObserverDesign { Bandwidth, Gains };
/// Which controller closes a sampled loop: the paper's method or a baseline. The two
/// backstepping variants start from the backstepping.* settings and change what
/// rt::sampled_1khz_variant / rt::tuned_1khz_variant change (docs/baselines.md).
enum class ControllerType { Proposed, Backstepping, Backstepping1kHz, BacksteppingTuned, Pid, Ladrc };

/// True for the three forms of the baseline (72): Backstepping, Backstepping1kHz, BacksteppingTuned.
[[nodiscard]] bool is_backstepping(ControllerType t) noexcept;

/// The name of a controller type as written in scenario files and `ehs compare --controllers`.
[[nodiscard]] const char* controller_type_name(ControllerType t) noexcept;
/// The type of a name; throws ScenarioError naming the valid ones if there is none.
[[nodiscard]] ControllerType parse_controller_type(const std::string& name);

/// Parses "proposed,backstepping,pid" (no duplicates, at least one). Throws ScenarioError.
[[nodiscard]] std::vector<ControllerType> parse_controller_list(const std::string& list);

/// Settings of the baseline controllers (backstepping.*, pid.*, ladrc.*). Their sample time,
/// rated current, stroke and fault policy are the controller.* settings shared with the proposed one.
struct BaselineSettings {
  rt::ConventionalBacksteppingGains backstepping;  ///< printed gains of (72), F_L
  double backstepping_velocity_filter_rad_s = 0.0;  ///< 0 = the raw forward difference, as printed
  rt::PressureSource backstepping_pressure = rt::PressureSource::Sensor;
  double backstepping_observer_bandwidth_rad_s = 2000.0;  ///< its HGESO (pressure = "observer")
  rt::PidParams pid;
  rt::LadrcParams ladrc;
};

/// Settings of the sampled-data loop (sim.mode = "sampled") and of the sampled controller.
struct SampledSettings {
  double sample_time_s = 1e-3;
  bool computation_delay = false;
  sim::SampledIntegrator integrator = sim::SampledIntegrator::Fehlberg78;
  std::int64_t seed = 1;
  sim::PositionSensorParams position_sensor;
  sim::PressureSensorParams pressure_sensor;
  sim::ValveDriveParams valve_drive;
  sim::SpoolParams spool;
  double rated_current_mA = 50.0;   ///< the controller's own saturation
  double kappa = 0.5;               ///< (k3 + k_d) Ts <= kappa
  double law_lead_samples = 0.5;
  double fault_decay_s = 0.02;
  int reinit_after_faults = 20;
};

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
  SampledSettings sampled;
  ControllerType controller_type = ControllerType::Proposed;
  BaselineSettings baselines;
  /// compare.controllers: if not empty, `ehs reproduce` runs this scenario as a comparison of
  /// these controllers, and it is the default of `ehs compare --controllers`.
  std::string compare_controllers;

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
/// The sampled-data loop specification of a scenario (the controller is made separately).
[[nodiscard]] sim::SampledLoopSpec sampled_spec(const Scenario& s);
/// The parameters of the sampled proposed controller (HGESO + (55)) of a scenario.
[[nodiscard]] rt::HgesoControllerParams proposed_controller_params(const Scenario& s);
/// The parameters of the baseline (72) for controller type Backstepping / Backstepping1kHz /
/// BacksteppingTuned (the variant applied according to s.controller_type).
[[nodiscard]] rt::ConventionalBacksteppingParams backstepping_params(const Scenario& s);
[[nodiscard]] rt::PidControllerParams pid_params(const Scenario& s);
[[nodiscard]] rt::LadrcControllerParams ladrc_params(const Scenario& s);
/// The fault policy shared by every sampled controller of the scenario.
[[nodiscard]] rt::SampleGuardParams guard_params(const Scenario& s);

}  // namespace ehs::io

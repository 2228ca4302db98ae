// SPDX-License-Identifier: BSD-3-Clause
// The configuration library ehs_config: a real-time controller's parameters from a scenario
// TOML text or a JSON text of the same keys (controller.type, controller.*, observer.*, plant.*,
// axis.*, reference.*, backstepping.*, pid.*, ladrc.*), for a PLC or embedded host that
// configures the real-time core from a file. It depends on the real-time core and toml++ only
// (not on the simulator or the scenario library); docs/packaging.md.
//
// The keys are walked from the same describe() descriptions as the scenario loader of `ehs run`
// (the section structs of rt/ and model/, and the controller, observer and backstepping sections
// below, which the scenario (ehs/scenario/schema.hpp) uses as they are). A refused value gives the same message as `ehs run`:
// "KEY: must be RULE (got VALUE)" (`ehs run` prefixes the file name).
//
// The translation from the sections to the rt parameter structs (proposed_params() etc.) is a
// template over the section holder: ehs::scenario's assembly (a Scenario) and this library (a
// ControllerConfig) use the same function.
#pragma once

#include <array>
#include <span>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <variant>

#include "ehs/model/describe.hpp"
#include "ehs/model/plant_params.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/rt/backstepping.hpp"
#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/hgeso.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"
#include "ehs/rt/reference.hpp"

namespace ehs::config {

/// Bad input: the message names the key, the rule and the value.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The controllers this library creates, in registry order: kControllerTypes of
/// controller_rows.hpp (the registry's rows that have a C ABI struct; defined there, which this
/// header includes at its end).
[[nodiscard]] inline std::span<const std::string_view> controller_types() noexcept;

/// The scenario's top-level sections that configure the simulation (and the design tools'
/// sections a scenario file may carry), not the controller: a scenario file is accepted whole,
/// these are skipped (a test checks the list against the scenario's sections).
inline constexpr std::array<std::string_view, 11> kSimulationSections{
    "scenario", "compare", "uncertainty", "friction", "load", "true_plant", "sim", "sensors", "actuator", "montecarlo",
    "excitation"};  // excitation: ehs excite's table (docs/identification.md)

/// observer.*: the HGESO design, all poles at -bandwidth (pole placement), or the gains l1..l4,
/// epsilon of (38) as given; which one is decided by the keys a file gives (use_gains is not a
/// key). In a sampled controller the discrete HGESO is designed from the bandwidth; l1..l4,
/// epsilon (the continuous gains of (38)) are refused. The scenario's [observer] is this struct.
struct ObserverSection {
  double bandwidth_rad_s = 5000.0;
  rt::HgesoGains gains;
  bool use_gains = false;
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    v.number(self.bandwidth_rad_s,
             {"bandwidth_rad_s", "rad/s",
              "HGESO pole placement: all poles of the error dynamics at -bandwidth (continuous), at "
              "exp(-bandwidth Ts) (sampled); excludes observer.l1..l4, epsilon"},
             param::positive());
    v.inline_fields(self.gains);
  }
  /// The continuous observer gains actually used.
  [[nodiscard]] rt::HgesoGains resolved() const {
    return use_gains ? gains : rt::HgesoGains::from_bandwidth(bandwidth_rad_s);
  }
};

/// controller.*: the controller type, and the proposed controller (55) with (13) and, in sampled
/// mode, its sample-rate settings. The scenario's [controller] is this struct, with the names of
/// every registry row (controller_rows.hpp) as the rule of `type`; here controller_types().
struct ControllerSection {
  std::string type = "proposed";
  rt::BacksteppingGains gains;
  double kappa = 0.5;             ///< sampled: (k3 + k_d) Ts <= kappa
  double law_lead_samples = 0.5;  ///< sampled: (55) on the estimate predicted this many periods ahead
  /// sampled: the controller's model of the valve gain is input_gain_factor x plant.kv (the
  /// observer's and the law's b_u, so beta of (9)); the simulated plant keeps plant.kv. > 1
  /// overestimates the input gain, which widens the tolerated valve-gain range upward (docs/design-tools.md).
  double input_gain_factor = 1.0;
  std::span<const std::string_view> type_names{controller_types()};  ///< the rule of `type` (not a key)
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    v.keyword(self.type, {"type", "-", "controller of the run: the paper's method or a baseline (docs/baselines.md)"},
              param::Names{self.type_names});
    v.inline_fields(self.gains);
    rt::describe_sampled_law(v, self.kappa, self.law_lead_samples);
    rt::describe_input_gain_factor(v, self.input_gain_factor);
  }
};

/// backstepping.*: the baseline (72) (controller.type = backstepping, backstepping_1khz,
/// backstepping_tuned). The scenario's [backstepping] is this struct.
struct BacksteppingSection {
  rt::ConventionalBacksteppingGains gains;
  double velocity_filter_rad_s = 0.0;  ///< 0 = the raw forward difference, as printed
  rt::PressureSource pressure = rt::PressureSource::Sensor;
  double observer_bandwidth_rad_s = 2000.0;  ///< its discrete HGESO (pressure = "observer")
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.inline_fields(self.gains);
    rt::describe_backstepping_options(v, self.velocity_filter_rad_s, self.pressure, self.observer_bandwidth_rad_s);
  }
};

/// The controller-relevant part of a scenario, with the scenario's defaults.
struct ControllerConfig {
  model::PlantParams plant;
  ObserverSection observer;
  ControllerSection controller;
  rt::ReferenceParams reference;
  rt::AxisSettings axis;
  BacksteppingSection backstepping;
  rt::PidParams pid;
  rt::LadrcParams ladrc;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    v.section(self.plant, {"plant", "-", "nominal plant, Table I (the controller and observer use it)"});
    v.section(self.observer, {"observer", "-", "HGESO (38)"});
    v.section(self.controller, {"controller", "-", "controller type and the gains of (55), (13)"});
    v.section(self.reference, {"reference", "-", "desired position x1d(t)"});
    v.section(self.axis, {"axis", "-", "settings every sampled controller of the axis shares"});
    v.section(self.backstepping, {"backstepping", "-", "baseline (72), docs/baselines.md"});
    v.section(self.pid, {"pid", "-", "baseline PID, docs/baselines.md"});
    v.section(self.ladrc, {"ladrc", "-", "baseline linear ADRC, docs/baselines.md"});
  }
};

// The translation of the sections into the rt parameter structs. S is anything with the
// members of ControllerConfig (ehs::scenario::Scenario, ControllerConfig).
template <class S>
[[nodiscard]] rt::HgesoControllerParams proposed_params(const S& s) {
  rt::HgesoControllerParams p;
  p.axis = s.axis;
  p.plant = s.plant;
  p.gains = s.controller.gains;
  p.reference = s.reference;
  p.observer.bandwidth_rad_s = s.observer.bandwidth_rad_s;
  p.kappa = s.controller.kappa;
  p.law_lead_samples = s.controller.law_lead_samples;
  p.input_gain_factor = s.controller.input_gain_factor;  // its own field: p.model_plant() applies it
  return p;
}
template <class S>
[[nodiscard]] rt::ConventionalBacksteppingParams backstepping_params(const S& s) {
  rt::ConventionalBacksteppingParams p;
  p.axis = s.axis;
  p.plant = s.plant;
  p.gains = s.backstepping.gains;
  p.reference = s.reference;
  p.velocity_filter_rad_s = s.backstepping.velocity_filter_rad_s;
  p.pressure_source = s.backstepping.pressure;
  p.observer.bandwidth_rad_s = s.backstepping.observer_bandwidth_rad_s;
  return p;
}
template <class S>
[[nodiscard]] rt::PidControllerParams pid_params(const S& s) {
  rt::PidControllerParams p;
  p.axis = s.axis;
  p.pid = s.pid;
  p.reference = s.reference;
  return p;
}
template <class S>
[[nodiscard]] rt::LadrcControllerParams ladrc_params(const S& s) {
  rt::LadrcControllerParams p;
  p.axis = s.axis;
  p.plant = s.plant;
  p.ladrc = s.ladrc;
  p.reference = s.reference;
  return p;
}

/// The parameters of one rt controller.
using ControllerParams = std::variant<rt::HgesoControllerParams, rt::ConventionalBacksteppingParams,
                                      rt::PidControllerParams, rt::LadrcControllerParams>;

/// The parameters of the controller `type` (a name of kControllerTypes; the backstepping
/// variants applied). Throws ConfigError for an unknown type.
[[nodiscard]] ControllerParams params_of(const ControllerConfig& c, std::string_view type);
/// params_of(c, c.controller.type).
[[nodiscard]] ControllerParams controller_params(const ControllerConfig& c);

/// Empty if valid; else the first problem, as `ehs run` reports it: the field rules of each
/// section, the observer design, and every controller's assembled parameters (prefixed
/// `controller.type = "NAME": `, as the scenario validation checks them whichever one runs).
[[nodiscard]] std::string validate(const ControllerConfig& c);

/// Reads a scenario TOML text (simulation sections skipped) / a JSON object with the same
/// nesting. Unknown keys or sections, wrong types and refused values throw ConfigError. The
/// result is validated. A JSON top-level "units" object (written by `ehs export --format json`)
/// is ignored; JSON having no infinity or NaN, the strings "inf", "-inf" and "nan" stand for them.
[[nodiscard]] ControllerConfig parse_toml(std::string_view text);
[[nodiscard]] ControllerConfig parse_json(std::string_view text);

/// The controller of a validated configuration.
[[nodiscard]] std::unique_ptr<rt::AxisController> make_controller(const ControllerConfig& c);

/// One key of a configuration: its path, unit, rule text and value as text.
struct KeyValue {
  std::string key, unit, rule;
  std::string value;  ///< shortest round-trip number, true/false, or the text (unquoted)
  enum class Kind { Number, Integer, Boolean, Text } kind = Kind::Number;
};
/// Every key of the configuration, in description order (observer.l1..l4, epsilon left out
/// unless given).
[[nodiscard]] std::vector<KeyValue> keys(const ControllerConfig& c);

}  // namespace ehs::config

// The registry rows (they use the sections and templates above); defines controller_types().
#include "ehs/config/controller_rows.hpp"

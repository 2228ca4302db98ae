// SPDX-License-Identifier: BSD-3-Clause
// The configuration library ehs_config: a real-time controller's parameters from a scenario
// TOML text or a JSON text of the same keys (controller.type, controller.*, observer.*, plant.*,
// axis.*, reference.*, backstepping.*, pid.*, ladrc.*, p_vff.*), for a PLC or embedded host that
// configures the real-time core from a file. It depends on the real-time core and toml++ only
// (not on the simulator or the scenario library); docs/packaging.md.
//
// ControllerConfig is the controller part of a scenario, declared once: the scenario
// (ehs/scenario/schema.hpp) is a ControllerConfig plus the simulation's sections. Its keys are
// walked from the describe() descriptions of the sections (controller_sections.hpp, rt/,
// model/), as `ehs run` walks them. A refused value gives the same message as `ehs run`:
// "KEY: must be RULE (got VALUE)" (`ehs run` prefixes the file name).
//
// The translation from the sections to the rt parameter structs (proposed_params() etc.,
// controller_sections.hpp) is a template over the section holder: the scenario's assembly and
// this library use the same function.
#pragma once

#include <array>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "ehs/config/controller_rows.hpp"
#include "ehs/config/controller_sections.hpp"
#include "ehs/model/describe.hpp"

namespace ehs::config {

/// Bad input: the message names the key, the rule and the value.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The scenario's top-level sections that configure the simulation (and the design tools'
/// sections a scenario file may carry), not the controller: a scenario file is accepted whole,
/// these are skipped. This library cannot see the scenario (it sits above): the list is kept here
/// and tests/scenario/test_schema.cpp derives it from the scenario's sections and compares.
inline constexpr std::array<std::string_view, 11> kSimulationSections{
    "scenario", "compare", "uncertainty", "friction", "load", "true_plant", "sim", "sensors", "actuator", "montecarlo",
    "excitation"};  // excitation: ehs excite's table (docs/identification.md)

namespace rows {
/// v.section(...) of the own sections of the rows this library creates (those with a C ABI
/// struct); the others are the scenario's only (kSimulationOnlySections).
template <class Own, class V, class... R>
void describe_created_own_sections(Own& own, V& v, List<R...>) {
  (
      [&] {
        if constexpr (kHasOwnSection<R> && kHasCStruct<R>) v.section(own.template get<typename R::Section>(), R::section);
      }(),
      ...);
}
}  // namespace rows

/// The controller-relevant part of a scenario, with the scenario's defaults. The scenario is one
/// (scenario::Scenario derives from it), so each controller section is declared once, here.
struct ControllerConfig {
  model::PlantParams plant;
  ObserverSection observer;
  ControllerSection controller;
  rt::ReferenceParams reference;
  rt::AxisSettings axis;
  BacksteppingSection backstepping;
  rt::PidParams pid;
  rt::LadrcParams ladrc;
  /// The sections of the registry's controllers that have their own (Row::Section of
  /// controller_rows.hpp, e.g. p_vff's [p_vff]).
  rows::OwnSections<rows::Registry> own_sections;

  /// A controller's own section: c.section<Row::Section>().
  template <class T>
  [[nodiscard]] T& section() noexcept {
    return own_sections.get<T>();
  }
  template <class T>
  [[nodiscard]] const T& section() const noexcept {
    return own_sections.get<T>();
  }

  // The sections' names and meanings, once (the scenario's describe() places them among its own).
  static constexpr param::Info kPlant{"plant", "-", "nominal plant, Table I (the controller and observer use it)"};
  static constexpr param::Info kObserver{"observer", "-", "HGESO (38)"};
  static constexpr param::Info kController{"controller", "-", "controller type and the gains of (55), (13)"};
  static constexpr param::Info kReference{"reference", "-", "desired position x1d(t)"};
  static constexpr param::Info kAxis{"axis", "-", "settings every sampled controller of the axis shares"};
  static constexpr param::Info kBackstepping{"backstepping", "-", "baseline (72), docs/baselines.md"};
  static constexpr param::Info kPid{"pid", "-", "baseline PID, docs/baselines.md"};
  static constexpr param::Info kLadrc{"ladrc", "-", "baseline linear ADRC, docs/baselines.md"};

  /// The configuration's keys: its sections, then the own sections of the rows it creates.
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    v.section(self.plant, kPlant);
    v.section(self.observer, kObserver);
    v.section(self.controller, kController);
    v.section(self.reference, kReference);
    v.section(self.axis, kAxis);
    v.section(self.backstepping, kBackstepping);
    v.section(self.pid, kPid);
    v.section(self.ladrc, kLadrc);
    rows::describe_created_own_sections(self.own_sections, v, rows::Registry{});
  }
};

/// The parameters of the controller `type` (a name of kControllerTypes; the backstepping
/// variants applied). Throws ConfigError for an unknown type.
[[nodiscard]] ControllerParams params_of(const ControllerConfig& c, std::string_view type);
/// params_of(c, c.controller.type).
[[nodiscard]] ControllerParams controller_params(const ControllerConfig& c);

/// Empty if valid; else the first problem, as `ehs run` reports it: the field rules of each
/// section, controller.type one of kControllerTypes (a scenario, which is a configuration, may
/// name any registry row), the observer design, and every controller's assembled parameters
/// (prefixed `controller.type = "NAME": `, as the scenario validation checks them whichever one runs).
[[nodiscard]] std::string validate(const ControllerConfig& c);

/// Reads a scenario TOML text (simulation sections skipped) / a JSON object with the same
/// nesting, with the reader the scenario loader uses (key_reader.hpp). Unknown keys or sections, wrong types and refused values throw ConfigError. The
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
/// unless given): the one lister's (param::KeyLister, describe_walk.hpp), as the key reference lists them.
[[nodiscard]] std::vector<KeyValue> keys(const ControllerConfig& c);

}  // namespace ehs::config

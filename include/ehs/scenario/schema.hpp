// SPDX-License-Identifier: BSD-3-Clause
// The scenario: one run (plant, friction, load, uncertainty, observer, controller, reference,
// axis, simulation, sensors, actuator, baselines): the controller configuration
// (config::ControllerConfig, whose sections it inherits) plus the simulation's sections, each the
// real parameter struct of model/, rt/ or sim/. Each struct describes its own fields (describe(),
// beside the struct); Scenario::describe() only names the sections. A scenario key is the path of names:
// plant.m, controller.k1, sensors.position.adc_bits, ...
//
// This header is the lowest part of ehs::scenario: the schema types. Reading and writing TOML is in
// scenario.hpp (scenario_toml.cpp, scenario_keys.cpp), turning a scenario into simulator and controller settings in
// scenario.hpp (assembly.cpp), the controllers in controllers.hpp.
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>

#include "ehs/config/controller_config.hpp"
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
#include "ehs/sim/continuous_settings.hpp"
#include "ehs/sim/sampled_settings.hpp"
#include "ehs/sim/sensors.hpp"
#include "ehs/sim/true_plant.hpp"
#include "ehs/sim/two_chamber.hpp"

namespace ehs::scenario {

/// Bad input: the message names the setting and the rule. The CLI maps it to exit code 2.
class ScenarioError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The names of the controller registry (controllers.hpp), in registry order.
[[nodiscard]] std::span<const std::string_view> controller_names() noexcept;

enum class SimMode { Continuous, Sampled };

/// The scenario.* keys. They are Scenario::name and Scenario::description (read everywhere);
/// this view describes them as one section (Str: std::string, or const std::string for a const Scenario).
template <class Str>
struct ScenarioInfo {
  Str& name;
  Str& description;
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    v.text(self.name, {"name", "-", "short name of the run, used in file and directory names"}, param::TextRule::FileName);
    v.text(self.description, {"description", "-", "one line on what the scenario shows"}, param::TextRule::Any);
  }
};

struct CompareSettings {
  std::string controllers;  ///< empty: not a comparison
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    v.text(self.controllers,
           {"controllers", "-",
            "comma-separated controller.type names; if set, `ehs reproduce` compares them on this scenario (the "
            "default of `ehs compare --controllers`)"},
           param::TextRule::List);
  }
};

struct SimSettings {
  SimMode mode = SimMode::Continuous;
  sim::ContinuousSimParams run;  ///< duration, tolerances, output interval, continuous integrator
  sim::SampledIntegrator sampled_integrator = sim::SampledIntegrator::Fehlberg78;
  bool computation_delay = false;
  int delay_samples = 0;
  std::int64_t seed = 1;
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.choice(self.mode, {"mode", "-", "continuous-time loop (the paper's simulations) or sampled-data loop"},
             Choices<SimMode>{{{"continuous", SimMode::Continuous}, {"sampled", SimMode::Sampled}}});
    v.inline_fields(self.run);
    v.choice(self.sampled_integrator, {"sampled_integrator", "-", "sampled mode: embedded RK pair between samples (odeint)"},
             Choices<sim::SampledIntegrator>{{{"fehlberg78", sim::SampledIntegrator::Fehlberg78},
                                              {"dopri5", sim::SampledIntegrator::Dopri5}}});
    v.flag(self.computation_delay,
           {"computation_delay", "-", "sampled mode: apply the command computed at sample k at k+1 (one-sample delay)"});
    v.integer(self.delay_samples,
              {"delay_samples", "-",
               "sampled mode: further whole samples between the controller and the valve (a fieldbus cycle), after "
               "computation_delay"},
              closed(0, sim::kMaxDelaySamples));
    v.integer(self.seed, {"seed", "-", "seed of every random draw (sensor noise); same seed, same run"}, at_least(0.0));
  }
};

struct SensorSettings {
  sim::PositionSensorParams position;
  sim::PressureSensorParams pressure;
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    v.section(self.position, {"position", "-", "position sensor (sampled mode)"});
    v.section(self.pressure, {"pressure", "-", "load-pressure sensor (sampled mode)"});
  }
};

struct ActuatorSettings {
  sim::ValveDriveParams drive;
  sim::SpoolParams spool;
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    v.inline_fields(self.drive);
    v.section(self.spool, {"spool", "-", "servo-valve spool dynamics (sampled mode)"});
  }
};

/// A scenario is the controller configuration (config::ControllerConfig: plant, observer,
/// controller, reference, axis, backstepping, pid, ladrc and the controllers' own sections, each
/// declared once there) plus the simulation's sections. Its [controller]'s type may be any row of
/// the registry (controller_names()), the configuration library's only those it creates.
struct Scenario : config::ControllerConfig {
  Scenario() { controller.type_names = controller_names(); }

  std::string name = "scenario";  ///< scenario.name
  std::string description;        ///< scenario.description
  CompareSettings compare;
  sim::Uncertainty uncertainty;
  sim::FrictionParams friction;
  sim::LoadParams load;
  sim::TruePlantSettings true_plant;
  SimSettings sim;
  SensorSettings sensors;
  ActuatorSettings actuator;

  /// Every key, the inherited sections among the simulation's in the order of the key reference
  /// (docs/scenario-keys.md), the controllers' own sections last.
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using C = config::ControllerConfig;
    ScenarioInfo<std::conditional_t<std::is_const_v<Self>, const std::string, std::string>> info{self.name,
                                                                                               self.description};
    v.section(info, {"scenario", "-", "what the run is"});
    v.section(self.compare, {"compare", "-", "comparison of controllers on this scenario"});
    v.section(self.plant, C::kPlant);
    v.section(self.uncertainty, {"uncertainty", "-", "relative deviations of the simulated plant from the nominal one"});
    v.section(self.friction, {"friction", "-", "friction (33) of the simulated plant"});
    v.section(self.load, {"load", "-", "load force F_L(t) on the simulated plant"});
    v.section(self.true_plant, {"true_plant", "-", "the simulated plant's model: (6) or the two-chamber cylinder (docs/fidelity.md)"});
    v.section(self.observer, C::kObserver);
    v.section(self.controller, C::kController);
    v.section(self.reference, C::kReference);
    v.section(self.axis, C::kAxis);
    v.section(self.sim, {"sim", "-", "simulation"});
    v.section(self.sensors, {"sensors", "-", "sensor models (sampled mode)"});
    v.section(self.actuator, {"actuator", "-", "valve drive and spool (sampled mode)"});
    v.section(self.backstepping, C::kBackstepping);
    v.section(self.pid, C::kPid);
    v.section(self.ladrc, C::kLadrc);
    param::describe(self.own_sections, v);
  }

  /// Empty if every setting is valid, alone and together; else the first problem, naming the
  /// key, the rule and the value.
  [[nodiscard]] std::string validate() const;
};

}  // namespace ehs::scenario

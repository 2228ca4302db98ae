// SPDX-License-Identifier: BSD-3-Clause
// The configuration library's sections (ehs_config, controller_config.hpp): the controller,
// observer and backstepping sections beside the rt and model structs they hold, the
// translation of a section holder into the rt parameter structs (proposed_params() etc.)
// (ControllerParams, the parameters of one rt controller, is derived from the rows). The registry rows
// (controller_rows.hpp) are written with these; ControllerConfig (controller_config.hpp) holds
// them, and the scenario (ehs/scenario/schema.hpp) is a ControllerConfig.
#pragma once

#include <span>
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

/// The controllers this library creates, in registry order: kControllerTypes of
/// controller_rows.hpp (the registry's rows that have a C ABI struct; defined there).
[[nodiscard]] inline std::span<const std::string_view> controller_types() noexcept;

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

// The translation of the sections into the rt parameter structs. S is anything with the
// members of ControllerConfig (a ControllerConfig, or the scenario, which is one).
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

// ControllerParams, the parameters of one rt controller: controller_rows.hpp, derived from the rows.

}  // namespace ehs::config

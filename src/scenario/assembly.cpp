// SPDX-License-Identifier: BSD-3-Clause
// A scenario's settings, together: the rules between sections (Scenario::validate), and the
// simulator and controller settings assembled from the sections (each section is a real
// parameter struct and is copied whole).
#include <fmt/format.h>

#include <array>
#include <cmath>

#include "ehs/config/controller_config.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/scenario/scenario_rules.hpp"
#include "ehs/model/describe_walk.hpp"

namespace ehs::scenario {
namespace {

using param::SectionValidator;  // ehs/model/describe_walk.hpp

// uncertainty.X must leave the simulated plant's X valid, named as uncertainty.X.
std::string check_uncertainty(const Scenario& s) {
  const model::PlantParams truth = s.uncertainty.apply(s.plant);
  struct Rule {
    std::string name;
    param::Range range;
  };
  struct Collect {
    std::vector<Rule> rules;
    void number(const double&, const param::Info& i, const param::Range& r) { rules.push_back({std::string(i.name), r}); }
  } c;
  param::describe(s.plant, c);
  std::array<double, 16> t{}, n{}, u{};
  std::size_t k = 0;
  param::for_each_number(const_cast<model::PlantParams&>(truth), [&](const param::Info&, double& x) { t[k++] = x; });
  k = 0;
  param::for_each_number(const_cast<model::PlantParams&>(s.plant), [&](const param::Info&, double& x) { n[k++] = x; });
  k = 0;
  param::for_each_number(const_cast<model::PlantParams&>(s.uncertainty.rel), [&](const param::Info&, double& x) { u[k++] = x; });
  for (std::size_t i = 0; i < c.rules.size(); ++i) {
    if (!c.rules[i].range.ok(t[i])) {
      return fmt::format("uncertainty.{0}: makes the simulated plant's {0} = plant.{0} * (1 + uncertainty.{0}) = {1} "
                         "* (1 + {2}) = {3}, which must be {4}",
                         c.rules[i].name, param::format_number(n[i]), param::format_number(u[i]),
                         param::format_number(t[i]), c.rules[i].range.text());
    }
  }
  if (auto e = truth.validate(); !e.empty()) return "uncertainty: the simulated plant: " + e;
  return {};
}

}  // namespace

std::string Scenario::validate() const {
  SectionValidator v;
  param::describe(*this, v);
  if (!v.error.empty()) return v.error;
  if (auto e = check_uncertainty(*this); !e.empty()) return e;
  const ControllerRow& row = scenario::controller(this->controller.type);
  if (!compare.controllers.empty()) {
    try {
      (void)parse_controller_list(compare.controllers);
    } catch (const ScenarioError& e) {
      return std::string("compare.controllers: ") + e.what();
    }
    if (sim.mode != SimMode::Sampled) return "compare.controllers: a comparison needs sim.mode = \"sampled\"";
  }
  if (sim.mode == SimMode::Continuous) {
    if (!row.continuous) {
      return fmt::format("controller.type: only \"proposed\" runs in sim.mode = \"continuous\" (got \"{}\"); baselines "
                         "are sampled controllers (set sim.mode = \"sampled\")",
                         this->controller.type);
    }
    if (observer.use_gains) {
      if (auto e = observer.gains.validate("observer."); !e.empty()) return e;  // Hurwitz (Theorem 2)
    }
    if (auto e = continuous_sim(*this).validate("sim."); !e.empty()) return e;
    if (auto e = sim::two_chamber_problem(uncertainty.apply(plant), friction, load, true_plant); !e.empty()) return e;
    return joint_rules(*this);
  }
  // Sampled mode.
  if (axis.sample_time_s > sim.run.duration_s) {
    return fmt::format("axis.sample_time_s: must be <= sim.duration_s (got {} > {})",
                       param::format_number(axis.sample_time_s), param::format_number(sim.run.duration_s));
  }
  {
    // A duration that is not a whole number of samples would be cut short without a word.
    const double n = sim.run.duration_s / axis.sample_time_s;
    if (std::abs(n - std::round(n)) > 1e-9 * n) {
      return fmt::format("sim.duration_s: in sim.mode = \"sampled\" it must be a whole multiple of axis.sample_time_s "
                         "(got {} / {} = {} samples)",
                         param::format_number(sim.run.duration_s), param::format_number(axis.sample_time_s),
                         param::format_number(n));
    }
  }
  {
    const double k = sim.run.output_interval_s / axis.sample_time_s;
    if (std::abs(k - std::round(k)) > 1e-9 * k) {
      return fmt::format("sim.output_interval_s: in sim.mode = \"sampled\" it must be a whole multiple of "
                         "axis.sample_time_s (got {} / {} = {})",
                         param::format_number(sim.run.output_interval_s), param::format_number(axis.sample_time_s),
                         param::format_number(k));
    }
  }
  if (observer.use_gains) {
    return "observer.l1..l4/epsilon: these are the continuous HGESO (38) gains; in sim.mode = \"sampled\" the "
           "discrete observer is designed from observer.bandwidth_rad_s";
  }
  if (row.check_selected != nullptr) {
    if (auto e = row.check_selected(*this); !e.empty()) return e;
  }
  // Every controller's assembled settings, whichever one runs: a file that `ehs compare` runs
  // with all of them must not fail on the third.
  for (const ControllerRow& c : scenario::controllers()) {
    if (auto e = c.check(*this); !e.empty()) return fmt::format("controller.type = \"{}\": {}", c.name, e);
  }
  if (auto e = sampled_spec(*this).validate(); !e.empty()) return "sampled loop: " + e;
  return joint_rules(*this);
}

sim::ContinuousSimParams continuous_sim(const Scenario& s) {
  sim::ContinuousSimParams p = s.sim.run;
  p.stroke_m = s.axis.stroke_m;
  return p;
}

sim::ContinuousLoopSpec continuous_spec(const Scenario& s) {
  sim::ContinuousLoopSpec spec;
  spec.nominal = s.plant;
  spec.true_params = s.uncertainty.apply(s.plant);
  spec.friction = s.friction;
  spec.load = s.load;
  spec.observer = s.observer.resolved();
  spec.controller = s.controller.gains;
  spec.reference = s.reference;
  spec.true_plant = s.true_plant;
  return spec;
}

sim::SampledLoopSpec sampled_spec(const Scenario& s) {
  sim::SampledLoopSpec spec;
  spec.nominal = s.plant;
  spec.true_params = s.uncertainty.apply(s.plant);
  spec.friction = s.friction;
  spec.load = s.load;
  spec.duration_s = s.sim.run.duration_s;
  spec.computation_delay = s.sim.computation_delay;
  spec.delay_samples = s.sim.delay_samples;
  spec.true_plant = s.true_plant;
  spec.position_sensor = s.sensors.position;
  spec.pressure_sensor = s.sensors.pressure;
  spec.valve_drive = s.actuator.drive;
  spec.spool = s.actuator.spool;
  spec.seed = static_cast<std::uint64_t>(s.sim.seed);
  spec.stroke_m = s.axis.stroke_m;
  spec.integration.rel_tol = s.sim.run.rel_tol;
  spec.integration.abs_tol = s.sim.run.abs_tol;
  spec.integration.method = s.sim.sampled_integrator;
  spec.integration.max_steps_per_s = s.sim.run.max_steps_per_s;
  spec.integration.max_wall_time_s = s.sim.run.max_wall_time_s;
  spec.max_trace_rows = s.sim.run.max_trace_rows;
  return spec;
}

rt::SampleGuardParams guard_params(const Scenario& s) { return s.axis; }

// The translation into the rt parameter structs is the configuration library's
// (ehs/config/controller_config.hpp), shared with ehs_config_create_from_toml.
rt::HgesoControllerParams proposed_controller_params(const Scenario& s) { return config::proposed_params(s); }
rt::ConventionalBacksteppingParams backstepping_params(const Scenario& s) { return config::backstepping_params(s); }
rt::PidControllerParams pid_params(const Scenario& s) { return config::pid_params(s); }
rt::LadrcControllerParams ladrc_params(const Scenario& s) { return config::ladrc_params(s); }

}  // namespace ehs::scenario

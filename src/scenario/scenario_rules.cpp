// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/scenario/scenario_rules.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <utility>

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/plausibility.hpp"
#include "ehs/rt/reference.hpp"

namespace ehs::scenario {

ReferenceBounds reference_bounds(const rt::ReferenceParams& r, double duration_s) {
  ReferenceBounds b;
  const rt::Reference ref(r);
  if (r.kind == rt::ReferenceKind::Sine) {
    const double w = 2.0 * std::numbers::pi * r.frequency_Hz;
    if (r.frequency_Hz * duration_s >= 1.0) {  // a whole period: the closed-form extremes are reached
      b.max_abs_position_m = std::abs(r.offset_m) + std::abs(r.amplitude_m);
      b.max_abs_velocity_m_per_s = std::abs(r.amplitude_m) * w;
      return b;
    }
    constexpr int kPoints = 20000;  // less than one period: sampled densely
    for (int k = 0; k <= kPoints; ++k) {
      const rt::ReferenceSample s = ref.at(duration_s * k / kPoints);
      b.max_abs_position_m = std::max(b.max_abs_position_m, std::abs(s.r));
      b.max_abs_velocity_m_per_s = std::max(b.max_abs_velocity_m_per_s, std::abs(s.rd));
    }
    return b;
  }
  // Smoothed step: monotone from offset_m towards offset_m + amplitude_m (no overshoot); its
  // velocity A w tau^3 e^-tau / 6 peaks at tau = 3 (rt/reference.hpp).
  b.max_abs_position_m = std::max(std::abs(r.offset_m), std::abs(ref.at(duration_s).r));
  const double w = r.filter_bandwidth_rad_s;
  if (duration_s <= r.step_time_s) return b;
  if (r.step_time_s + 3.0 / w <= duration_s) {
    b.max_abs_velocity_m_per_s = std::abs(r.amplitude_m) * w * 27.0 * std::exp(-3.0) / 6.0;
  } else {
    b.max_abs_velocity_m_per_s = std::abs(ref.at(duration_s).rd);
  }
  return b;
}

namespace {

// The plant keys each coefficient of (6) is derived from, for messages.
double max_abs_load_N(const sim::LoadParams& l, double duration_s) {
  switch (l.kind) {
    case sim::LoadKind::Constant: return std::abs(l.value_N);
    case sim::LoadKind::Step: return l.step_time_s <= duration_s ? std::abs(l.value_N) : 0.0;
    case sim::LoadKind::Sine: return std::abs(l.value_N) + std::abs(l.amplitude_N);
  }
  return 0.0;
}

// A lower bound of |F_L| over the run (the load the valve must always work against).
double min_abs_load_N(const sim::LoadParams& l) {
  switch (l.kind) {
    case sim::LoadKind::Constant: return std::abs(l.value_N);
    case sim::LoadKind::Step: return l.step_time_s == 0.0 ? std::abs(l.value_N) : 0.0;
    case sim::LoadKind::Sine: return std::max(0.0, std::abs(l.value_N) - std::abs(l.amplitude_N));
  }
  return 0.0;
}

/// Text settings are one line of printable text.
std::string text_rules(const Scenario& s) {
  // Text settings are one line of printable text: a control character (a newline above all) has
  // no place in a name or a one-line description, and multi-line strings are where a TOML
  // writer's quoting breaks (the resolved scenario must load again).
  for (const auto& [key, value] : {std::pair<const char*, const std::string*>{"scenario.name", &s.name},
                                   {"scenario.description", &s.description},
                                   {"compare.controllers", &s.compare.controllers}}) {
    for (std::size_t i = 0; i < value->size(); ++i) {
      const auto c = static_cast<unsigned char>((*value)[i]);
      if (c < 0x20 || c == 0x7F) {
        return fmt::format("{}: must be one line of printable text (control character 0x{:02X} at offset {})", key,
                           static_cast<unsigned>(c), i);
      }
    }
  }
  return {};
}

/// The uncertainty factors: the simulated plant stays within a factor of the nominal one.
std::string uncertainty_rules(const Scenario& s) {
  {
    std::string e;
    param::for_each_number(const_cast<model::PlantParams&>(s.uncertainty.rel), [&](const param::Info& i, double& rel) {
      const double factor = 1.0 + rel;
      if (!e.empty() || (factor >= 1.0 / kMaxUncertaintyFactor && factor <= kMaxUncertaintyFactor)) return;
      e = fmt::format(
          "uncertainty.{0}: {1} is implausible: the simulated plant's {0} would be {2} times the nominal one (allowed: "
          "{3} .. {4} times, i.e. uncertainty.{0} in [{5}, {6}])",
          i.name, rel, factor, 1.0 / kMaxUncertaintyFactor, kMaxUncertaintyFactor, 1.0 / kMaxUncertaintyFactor - 1.0,
          kMaxUncertaintyFactor - 1.0);
    });
    if (!e.empty()) return e;
  }
  return {};
}

/// Friction against the piston's largest force Ps Ap, and a tanh slope that a solver can follow.
std::string friction_rules(const Scenario& s) {
  const model::PlantParams& nominal = s.plant;
  const double piston_force_N = nominal.Ps_Pa * nominal.Ap_m2;
  const double max_friction_N = kMaxFrictionPerPistonForce * piston_force_N;
  auto friction_rule = [&](const char* key, double value_N, const char* unit, const char* what) -> std::string {
    if (value_N <= max_friction_N) return {};
    return fmt::format(
        "friction.{} = {} {} is implausible: {} more than {} times the piston's largest force plant.Ps * plant.Ap = "
        "{} N",
        key, value_N, unit, what, kMaxFrictionPerPistonForce, piston_force_N);
  };
  if (auto e = friction_rule("fc", s.friction.fc_N, "N", "it is"); !e.empty()) return e;
  if (auto e = friction_rule("fs", s.friction.fs_N, "N", "it is"); !e.empty()) return e;
  if (auto e = friction_rule("fv", s.friction.fv_Ns_per_m, "N s/m", "at 1 m/s it is"); !e.empty()) return e;
  if (s.friction.tanh_slope_s_per_m > kMaxTanhSlope_s_per_m) {
    return fmt::format("friction.tanh_slope = {} s/m is implausible: more than {} s/m (tanh(s v) switching within "
                       "1 um/s)",
                       s.friction.tanh_slope_s_per_m, kMaxTanhSlope_s_per_m);
  }

  return {};
}

/// The sample count of a sampled run: bounded (and no overflowing conversion) before the run.
std::string sample_count_rule(const Scenario& s) {
  const double duration = s.sim.run.duration_s;
  if (s.sim.mode == SimMode::Sampled) {
    const double samples = std::floor(duration / s.axis.sample_time_s + 1e-9) + 1.0;
    if (!(samples <= static_cast<double>(s.sim.run.max_trace_rows))) {
      return fmt::format(
          "axis.sample_time_s: sim.duration_s / axis.sample_time_s = {} / {} gives {:.6g} samples, more "
          "than sim.max_trace_rows = {} (every sample is kept for the metrics; lengthen axis.sample_time_s, "
          "shorten sim.duration_s or raise sim.max_trace_rows)",
          duration, s.axis.sample_time_s, samples, s.sim.run.max_trace_rows);
    }
  }

  return {};
}

/// The load against the supply pressure: |F_L| / Ap >= Ps means |P_L| at or beyond P_s.
std::string load_rules(const Scenario& s) {
  const double duration = s.sim.run.duration_s;
  const model::PlantParams& nominal = s.plant;
  const model::PlantParams true_plant = s.uncertainty.apply(s.plant);
  const double load_N = max_abs_load_N(s.load, duration);
  for (const auto* p : {&nominal, &true_plant}) {
    const double pl = load_N / p->Ap_m2;
    if (pl >= p->Ps_Pa) {
      return fmt::format(
          "load.value_N{}: |F_L| up to {} N needs a load pressure |P_L| = |F_L| / A_p = {} Pa, at or beyond the "
          "{} supply pressure P_s = {} Pa (plant.Ps; the piston's largest force is P_s A_p = {} N)",
          s.load.kind == sim::LoadKind::Sine ? ", load.amplitude_N" : "", load_N, pl,
          p == &nominal ? "nominal" : "simulated", p->Ps_Pa, p->Ps_Pa * p->Ap_m2);
    }
  }

  return {};
}

/// The reference within the stroke, and the flow it needs within the valve's at the rated current.
std::string reference_rules(const Scenario& s) {
  const double duration = s.sim.run.duration_s;
  const model::PlantParams& nominal = s.plant;
  // The reference within the stroke.
  const ReferenceBounds rb = reference_bounds(s.reference, duration);
  if (rb.max_abs_position_m > s.axis.stroke_m) {
    return fmt::format(
        "reference.amplitude_m, reference.offset_m: the reference reaches |x1d| = {} m, beyond axis.stroke_m = {} m "
        "(amplitude {} m, offset {} m)",
        rb.max_abs_position_m, s.axis.stroke_m, s.reference.amplitude_m, s.reference.offset_m);
  }

  // The rated current against the flow the reference needs (sampled runs saturate the command):
  // A_p max|dx1d/dt| <= Cd w kv i_rated sqrt((P_s - |P_L|) / rho), nominal valve (1), P_L from the load.
  if (s.sim.mode == SimMode::Sampled) {
    double i_rated = s.axis.rated_current_mA;
    const char* key = "axis.rated_current_mA";
    const double amp = s.actuator.drive.rated_current_mA;
    if (amp > 0.0 && amp < i_rated) {
      i_rated = amp;
      key = "actuator.rated_current_mA";
    }
    const double pl = min_abs_load_N(s.load) / nominal.Ap_m2;
    const double q_valve = nominal.Cd * nominal.w_m * nominal.kv_m_per_mA * i_rated *
                           std::sqrt(std::max(0.0, nominal.Ps_Pa - pl) / nominal.rho_kg_per_m3);
    const double q_need = nominal.Ap_m2 * rb.max_abs_velocity_m_per_s;
    if (q_need > q_valve) {
      return fmt::format(
          "{} = {} mA cannot track the reference: it needs a flow A_p max|dx1d/dt| = {:.4g} m^3/s ({:.4g} m/s), the "
          "nominal valve gives at most Cd w kv i sqrt((P_s - |P_L|)/rho) = {:.4g} m^3/s at that current (|P_L| = {:.4g} "
          "Pa from the load); raise {} or slow the reference (reference.amplitude_m, reference.frequency_Hz)",
          key, i_rated, q_need, rb.max_abs_velocity_m_per_s, q_valve, pl, key);
    }
  }
  return {};
}

}  // namespace

std::string joint_rules(const Scenario& s) {
  if (auto e = text_rules(s); !e.empty()) return e;
  // The joint rules of the controller's settings: the real-time core's own (every controller's
  // validate() calls them, so the C ABI and the configuration library refuse the same), here for
  // every mode (a continuous run creates no sampled controller).
  if (auto e = rt::check_joint_rules(s.plant, s.axis.rated_current_mA); !e.empty()) return e;
  if (auto e = rt::check_compensated_load(s.plant, s.backstepping.gains.load_force_N); !e.empty()) return e;
  // What remains concerns the simulation only: the simulated plant, friction and load, the run's
  // reference and duration. The coefficients of (6) of the nominal and the simulated plant are
  // PlantParams::validate()'s rules, checked (by key) before these.
  for (auto rule : {uncertainty_rules, friction_rules, sample_count_rule, load_rules, reference_rules}) {
    if (auto e = rule(s); !e.empty()) return e;
  }
  return {};
}

}  // namespace ehs::scenario

#include "ehs/io/scenario.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <set>
#include <fstream>
#include <sstream>
#include <toml++/toml.h>
#include <limits>
#include <type_traits>
#include <variant>

namespace ehs::io {
namespace {

using Value = std::variant<double, std::int64_t, bool, std::string>;
enum class Kind { Real, Integer, Boolean, Text };

// One settable key. `get` renders the current value; `set` assigns or returns an error.
struct Field {
  std::string key;
  std::string unit;
  std::string rule;
  std::string meaning;
  Kind kind = Kind::Real;
  std::vector<std::string> choices;  // for text fields with a fixed set of values
  std::function<Value(const Scenario&)> get;
  std::function<void(Scenario&, const Value&)> set;
};

template <class Ref>
Field real(std::string key, std::string unit, std::string rule, std::string meaning, Ref ref) {
  Field f{std::move(key), std::move(unit), std::move(rule), std::move(meaning), Kind::Real, {}, {}, {}};
  f.get = [ref](const Scenario& s) { return Value{ref(const_cast<Scenario&>(s))}; };
  f.set = [ref](Scenario& s, const Value& v) { ref(s) = std::get<double>(v); };
  return f;
}

// An integer setting stored in any integral member (the loader checks that the value fits).
template <class Ref>
Field integer(std::string key, std::string unit, std::string rule, std::string meaning, Ref ref) {
  Field f{std::move(key), std::move(unit), std::move(rule), std::move(meaning), Kind::Integer, {}, {}, {}};
  f.get = [ref](const Scenario& s) { return Value{static_cast<std::int64_t>(ref(const_cast<Scenario&>(s)))}; };
  f.set = [ref](Scenario& s, const Value& v) {
    using T = std::remove_reference_t<decltype(ref(s))>;
    ref(s) = static_cast<T>(std::get<std::int64_t>(v));
  };
  f.choices = {};
  return f;
}

template <class Ref>
Field boolean(std::string key, std::string meaning, Ref ref) {
  Field f{std::move(key), "-", "true or false", std::move(meaning), Kind::Boolean, {}, {}, {}};
  f.get = [ref](const Scenario& s) { return Value{static_cast<bool>(ref(const_cast<Scenario&>(s)))}; };
  f.set = [ref](Scenario& s, const Value& v) { ref(s) = std::get<bool>(v); };
  return f;
}

template <class E>
Field choice(std::string key, std::string meaning, std::vector<std::pair<std::string, E>> map,
             std::function<E&(Scenario&)> ref) {
  Field f{std::move(key), "-", "", std::move(meaning), Kind::Text, {}, {}, {}};
  for (auto& [n, e] : map) f.choices.push_back(n);
  f.rule = "one of: " + fmt::format("{}", fmt::join(f.choices, ", "));
  f.get = [map, ref](const Scenario& s) {
    const E e = ref(const_cast<Scenario&>(s));
    for (auto& [n, v] : map) {
      if (v == e) return Value{n};
    }
    return Value{std::string("?")};
  };
  f.set = [map, ref](Scenario& s, const Value& v) {
    for (auto& [n, e] : map) {
      if (n == std::get<std::string>(v)) ref(s) = e;
    }
  };
  return f;
}

Field text(std::string key, std::string meaning, std::function<std::string&(Scenario&)> ref) {
  Field f{std::move(key), "-", "any text", std::move(meaning), Kind::Text, {}, {}, {}};
  f.get = [ref](const Scenario& s) { return Value{ref(const_cast<Scenario&>(s))}; };
  f.set = [ref](Scenario& s, const Value& v) { ref(s) = std::get<std::string>(v); };
  return f;
}

const std::vector<std::pair<std::string, ControllerType>>& controller_type_map() {
  static const std::vector<std::pair<std::string, ControllerType>> m = {
      {"proposed", ControllerType::Proposed},
      {"backstepping", ControllerType::Backstepping},
      {"backstepping_1khz", ControllerType::Backstepping1kHz},
      {"backstepping_tuned", ControllerType::BacksteppingTuned},
      {"pid", ControllerType::Pid},
      {"ladrc", ControllerType::Ladrc}};
  return m;
}

const std::vector<Field>& fields() {
  static const std::vector<Field> table = [] {
    std::vector<Field> t;
    t.push_back(text("scenario.name", "short name of the run, used in file names and summaries",
                     [](Scenario& s) -> std::string& { return s.name; }));
    t.push_back(text("scenario.description", "one line on what the scenario shows",
                     [](Scenario& s) -> std::string& { return s.description; }));
    t.push_back(text("compare.controllers",
                     "comma-separated controller.type names; if set, `ehs reproduce` compares them on this scenario "
                     "(the default of `ehs compare --controllers`)",
                     [](Scenario& s) -> std::string& { return s.compare_controllers; }));
    for (const auto& pf : model::kPlantFields) {
      auto m = pf.member;
      t.push_back(real(std::string("plant.") + pf.key, pf.unit, "finite, > 0 (k, b, Cil, Cel: >= 0)",
                       std::string(pf.meaning) + " (nominal: the controller and observer use it; the simulated plant "
                       "applies uncertainty." + pf.key + ")",
                       [m](Scenario& s) -> double& { return s.plant.*m; }));
    }
    for (const auto& pf : model::kPlantFields) {
      auto m = pf.member;
      t.push_back(real(std::string("uncertainty.") + pf.key, "-", "finite, > -1",
                       std::string("relative deviation of the simulated plant's ") + pf.key +
                           ": true = nominal * (1 + value)",
                       [m](Scenario& s) -> double& { return s.uncertainty.rel.*m; }));
    }
    t.push_back(real("friction.fv", "N s/m", ">= 0", "viscous friction coefficient f_v of (33)",
                     [](Scenario& s) -> double& { return s.friction.fv_Ns_per_m; }));
    t.push_back(real("friction.fc", "N", ">= 0", "Coulomb friction f_c of (33)",
                     [](Scenario& s) -> double& { return s.friction.fc_N; }));
    t.push_back(real("friction.fs", "N", ">= 0", "static friction f_s of (33)",
                     [](Scenario& s) -> double& { return s.friction.fs_N; }));
    t.push_back(real("friction.cs", "m/s", "> 0", "Stribeck velocity c_s of (33) (exponent squared, see docs)",
                     [](Scenario& s) -> double& { return s.friction.cs_m_per_s; }));
    t.push_back(real("friction.tanh_slope", "s/m", ">= 0", "slope of tanh(slope * v) in (33); the paper prints 1",
                     [](Scenario& s) -> double& { return s.friction.tanh_slope_s_per_m; }));
    t.push_back(choice<sim::LoadKind>("load.type", "load force profile F_L(t)",
                                      {{"constant", sim::LoadKind::Constant},
                                       {"step", sim::LoadKind::Step},
                                       {"sine", sim::LoadKind::Sine}},
                                      [](Scenario& s) -> sim::LoadKind& { return s.load.kind; }));
    t.push_back(real("load.value_N", "N", "finite", "constant value, step height, or sine mean of F_L",
                     [](Scenario& s) -> double& { return s.load.value_N; }));
    t.push_back(real("load.step_time_s", "s", ">= 0", "time of the load step (load.type = \"step\")",
                     [](Scenario& s) -> double& { return s.load.step_time_s; }));
    t.push_back(real("load.amplitude_N", "N", "finite", "sine amplitude (load.type = \"sine\")",
                     [](Scenario& s) -> double& { return s.load.amplitude_N; }));
    t.push_back(real("load.frequency_Hz", "Hz", ">= 0", "sine frequency (load.type = \"sine\")",
                     [](Scenario& s) -> double& { return s.load.frequency_Hz; }));
    t.push_back(real("observer.bandwidth_rad_s", "rad/s", "> 0",
                     "HGESO pole placement: all poles of the error dynamics at -bandwidth (excludes observer.l1..l4, "
                     "epsilon)",
                     [](Scenario& s) -> double& { return s.observer_bandwidth_rad_s; }));
    for (int i = 0; i < 4; ++i) {
      t.push_back(real(fmt::format("observer.l{}", i + 1), "-", "A_eta Hurwitz",
                       fmt::format("HGESO gain l{} of (38); L{} = l{} / epsilon^{}", i + 1, i + 1, i + 1, i + 1),
                       [i](Scenario& s) -> double& { return s.observer_gains.l[static_cast<std::size_t>(i)]; }));
    }
    t.push_back(real("observer.epsilon", "-", "> 0", "HGESO epsilon of (38)",
                     [](Scenario& s) -> double& { return s.observer_gains.epsilon; }));
    t.push_back(real("controller.k1", "1/s", "> 0", "backstepping gain k1 of (55)",
                     [](Scenario& s) -> double& { return s.controller.k1; }));
    t.push_back(real("controller.k2", "1/s", "> 0", "backstepping gain k2 of (55)",
                     [](Scenario& s) -> double& { return s.controller.k2; }));
    t.push_back(real("controller.k3", "1/s", "> 0", "backstepping gain k3 of (55) (Table I's \"k4 = 350\")",
                     [](Scenario& s) -> double& { return s.controller.k3; }));
    t.push_back(real("controller.k4", "s^2/m", ">= 0", "nonlinear gain factor of (13); 0 disables the nonlinear gain",
                     [](Scenario& s) -> double& { return s.controller.k4; }));
    t.push_back(real("controller.v", "m^2/s^6", "> 0", "v of (13)",
                     [](Scenario& s) -> double& { return s.controller.v; }));
    t.push_back(real("controller.kd_max_rad_s", "rad/s", ">= 0 (inf = unbounded)",
                     "upper bound on k_d of (13); unbounded in continuous time",
                     [](Scenario& s) -> double& { return s.controller.kd_max_rad_s; }));
    t.push_back(choice<rt::ReferenceKind>("reference.type", "desired position x1d(t)",
                                          {{"sine", rt::ReferenceKind::Sine}, {"step", rt::ReferenceKind::SmoothedStep}},
                                          [](Scenario& s) -> rt::ReferenceKind& { return s.reference.kind; }));
    t.push_back(real("reference.amplitude_m", "m", "finite", "sine amplitude, or step height",
                     [](Scenario& s) -> double& { return s.reference.amplitude_m; }));
    t.push_back(real("reference.frequency_Hz", "Hz", ">= 0", "sine frequency (0.02 sin(pi t): 0.5 Hz)",
                     [](Scenario& s) -> double& { return s.reference.frequency_Hz; }));
    t.push_back(real("reference.phase_rad", "rad", "finite", "sine phase",
                     [](Scenario& s) -> double& { return s.reference.phase_rad; }));
    t.push_back(real("reference.offset_m", "m", "finite", "sine offset, or step start value",
                     [](Scenario& s) -> double& { return s.reference.offset_m; }));
    t.push_back(real("reference.step_time_s", "s", ">= 0", "time of the step",
                     [](Scenario& s) -> double& { return s.reference.step_time_s; }));
    t.push_back(real("reference.filter_bandwidth_rad_s", "rad/s", "> 0",
                     "bandwidth of the 4th-order critically damped step prefilter",
                     [](Scenario& s) -> double& { return s.reference.filter_bandwidth_rad_s; }));
    t.push_back(choice<SimMode>("sim.mode", "continuous-time loop (the paper's simulations) or sampled-data loop",
                                {{"continuous", SimMode::Continuous}, {"sampled", SimMode::Sampled}},
                                [](Scenario& s) -> SimMode& { return s.mode; }));
    t.push_back(real("sim.duration_s", "s", "> 0", "simulated time",
                     [](Scenario& s) -> double& { return s.sim.duration_s; }));
    t.push_back(real("sim.rel_tol", "-", "in (0, 1)", "relative tolerance of the error-controlled integration",
                     [](Scenario& s) -> double& { return s.sim.rel_tol; }));
    t.push_back(real("sim.abs_tol", "-", "> 0", "absolute tolerance on the scaled state (see docs)",
                     [](Scenario& s) -> double& { return s.sim.abs_tol; }));
    t.push_back(real("sim.output_interval_s", "s", "> 0, <= duration", "interval between rows of trace.csv (sampled mode: a whole multiple of controller.sample_time_s; the metrics always use every sample)",
                     [](Scenario& s) -> double& { return s.sim.output_interval_s; }));
    t.push_back(real("sim.stroke_m", "m", "> 0", "the run stops when |x1| exceeds this (the rig: +-0.043 m)",
                     [](Scenario& s) -> double& { return s.sim.stroke_m; }));
    t.push_back(choice<sim::ContinuousIntegrator>(
        "sim.integrator",
        "continuous mode: dopri5 (explicit RK, odeint) or cvode_bdf (implicit BDF, SUNDIALS CVODE); "
        "docs/continuous-simulation.md",
        {{"dopri5", sim::ContinuousIntegrator::Dopri5}, {"cvode_bdf", sim::ContinuousIntegrator::CvodeBdf}},
        [](Scenario& s) -> sim::ContinuousIntegrator& { return s.sim.integrator; }));
    // Sampled-data loop (sim.mode = "sampled"): timing, sensors, valve drive, sampled controller.
    t.push_back(real("controller.sample_time_s", "s", "> 0, <= duration", "controller sample time Ts (sampled mode)",
                     [](Scenario& s) -> double& { return s.sampled.sample_time_s; }));
    t.push_back(choice<sim::SampledIntegrator>(
        "sim.sampled_integrator", "sampled mode: embedded RK pair between samples (odeint)",
        {{"fehlberg78", sim::SampledIntegrator::Fehlberg78}, {"dopri5", sim::SampledIntegrator::Dopri5}},
        [](Scenario& s) -> sim::SampledIntegrator& { return s.sampled.integrator; }));
    t.push_back(boolean("sim.computation_delay",
                        "sampled mode: apply the command computed at sample k at k+1 (one-sample delay)",
                        [](Scenario& s) -> bool& { return s.sampled.computation_delay; }));
    t.push_back(integer("sim.seed", "-", ">= 0", "seed of every random draw (sensor noise); same seed, same run",
                        [](Scenario& s) -> std::int64_t& { return s.sampled.seed; }));
    t.push_back(integer("sensors.position.adc_bits", "bit", "0..31 (0 = ideal)", "position ADC resolution",
                        [](Scenario& s) -> int& { return s.sampled.position_sensor.adc_bits; }));
    t.push_back(real("sensors.position.adc_min_m", "m", "< max", "lower end of the position ADC range",
                     [](Scenario& s) -> double& { return s.sampled.position_sensor.adc_min_m; }));
    t.push_back(real("sensors.position.adc_max_m", "m", "> min", "upper end of the position ADC range",
                     [](Scenario& s) -> double& { return s.sampled.position_sensor.adc_max_m; }));
    t.push_back(real("sensors.position.noise_std_m", "m", ">= 0", "std of additive Gaussian position noise",
                     [](Scenario& s) -> double& { return s.sampled.position_sensor.noise_std_m; }));
    t.push_back(boolean("sensors.pressure.enabled", "a load-pressure sensor is fitted (else the controller gets NaN)",
                        [](Scenario& s) -> bool& { return s.sampled.pressure_sensor.enabled; }));
    t.push_back(real("sensors.pressure.noise_std_Pa", "Pa", ">= 0", "std of additive Gaussian pressure noise",
                     [](Scenario& s) -> double& { return s.sampled.pressure_sensor.noise_std_Pa; }));
    t.push_back(integer("sensors.pressure.adc_bits", "bit", "0..31 (0 = ideal)", "pressure ADC resolution over +-P_s",
                        [](Scenario& s) -> int& { return s.sampled.pressure_sensor.adc_bits; }));
    t.push_back(integer("actuator.dac_bits", "bit", "0..31 (0 = ideal)", "current DAC resolution",
                        [](Scenario& s) -> int& { return s.sampled.valve_drive.dac_bits; }));
    t.push_back(real("actuator.dac_range_mA", "mA", "> 0", "DAC full scale +-range",
                     [](Scenario& s) -> double& { return s.sampled.valve_drive.dac_range_mA; }));
    t.push_back(real("actuator.rated_current_mA", "mA", ">= 0 (0 = none)", "amplifier saturation of the valve current",
                     [](Scenario& s) -> double& { return s.sampled.valve_drive.rated_current_mA; }));
    t.push_back(integer("actuator.spool_order", "-", "0, 1 or 2", "servo-valve spool dynamics: 0 ideal (1), 1st or 2nd order",
                        [](Scenario& s) -> int& { return s.sampled.spool.order; }));
    t.push_back(real("actuator.spool_bandwidth_Hz", "Hz", "> 0", "spool corner (order 1) or natural (order 2) frequency",
                     [](Scenario& s) -> double& { return s.sampled.spool.bandwidth_Hz; }));
    t.push_back(real("actuator.spool_damping", "-", "> 0", "spool damping ratio (order 2)",
                     [](Scenario& s) -> double& { return s.sampled.spool.damping; }));
    t.push_back(choice<ControllerType>(
        "controller.type",
        "controller of a sampled run: the paper's method (55), the baseline (72) as printed, its 1 kHz variant "
        "(k2b = 1500, velocity filter 300 rad/s), its tuned variant (also k0b = 1e5), PID or linear ADRC",
        controller_type_map(), [](Scenario& s) -> ControllerType& { return s.controller_type; }));
    t.push_back(real("controller.rated_current_mA", "mA", "> 0", "sampled controller: command saturation",
                     [](Scenario& s) -> double& { return s.sampled.rated_current_mA; }));
    t.push_back(real("controller.kappa", "-", "in (0, 1]", "sampled controller: bound (k3 + k_d) Ts <= kappa on (13)",
                     [](Scenario& s) -> double& { return s.sampled.kappa; }));
    t.push_back(real("controller.law_lead_samples", "-", "[0, 2]",
                     "sampled controller: evaluate (55) on the estimate predicted this many periods ahead",
                     [](Scenario& s) -> double& { return s.sampled.law_lead_samples; }));
    t.push_back(real("controller.fault_decay_s", "s", "> 0", "fault policy: decay time constant of the held current",
                     [](Scenario& s) -> double& { return s.sampled.fault_decay_s; }));
    t.push_back(integer("controller.reinit_after_faults", "-", ">= 0",
                        "fault policy: re-initialise the observer after more consecutive faults than this",
                        [](Scenario& s) -> int& { return s.sampled.reinit_after_faults; }));
    // Baselines (controller.type = backstepping*, pid, ladrc); docs/baselines.md.
    t.push_back(real("backstepping.k0b", "1/s", ">= 0", "integral gain of (72) (printed: 10)",
                     [](Scenario& s) -> double& { return s.baselines.backstepping.k0b; }));
    t.push_back(real("backstepping.k1b", "1/s", "> 0", "gain k1b of (72) (printed: 1300)",
                     [](Scenario& s) -> double& { return s.baselines.backstepping.k1b; }));
    t.push_back(real("backstepping.k2b", "1/s", "> 0", "gain k2b of (72) (printed: 6000)",
                     [](Scenario& s) -> double& { return s.baselines.backstepping.k2b; }));
    t.push_back(real("backstepping.k3b", "1/s", "> 0", "gain k3b of (72) (printed: 120)",
                     [](Scenario& s) -> double& { return s.baselines.backstepping.k3b; }));
    t.push_back(real("backstepping.load_force_N", "N", "finite", "the load F_L that (72) compensates (a4 F_L)",
                     [](Scenario& s) -> double& { return s.baselines.backstepping.load_force_N; }));
    t.push_back(real("backstepping.velocity_filter_rad_s", "rad/s", ">= 0 (0 = off)",
                     "low-pass on the forward-difference velocity (the printed controller: off)",
                     [](Scenario& s) -> double& { return s.baselines.backstepping_velocity_filter_rad_s; }));
    t.push_back(choice<rt::PressureSource>(
        "backstepping.pressure", "load pressure x3 of (72): the pressure sensor (sensors.pressure) or the HGESO",
        {{"sensor", rt::PressureSource::Sensor}, {"observer", rt::PressureSource::Observer}},
        [](Scenario& s) -> rt::PressureSource& { return s.baselines.backstepping_pressure; }));
    t.push_back(real("backstepping.observer_bandwidth_rad_s", "rad/s", "> 0",
                     "bandwidth of the discrete HGESO that estimates x3 (backstepping.pressure = \"observer\")",
                     [](Scenario& s) -> double& { return s.baselines.backstepping_observer_bandwidth_rad_s; }));
    t.push_back(real("pid.kp", "mA/m", ">= 0", "PID proportional gain",
                     [](Scenario& s) -> double& { return s.baselines.pid.kp; }));
    t.push_back(real("pid.ki", "mA/(m s)", ">= 0", "PID integral gain",
                     [](Scenario& s) -> double& { return s.baselines.pid.ki; }));
    t.push_back(real("pid.kd", "mA s/m", ">= 0", "PID derivative gain (on the measurement)",
                     [](Scenario& s) -> double& { return s.baselines.pid.kd; }));
    t.push_back(real("pid.derivative_filter_s", "s", ">= 0", "time constant Tf of the derivative filter",
                     [](Scenario& s) -> double& { return s.baselines.pid.derivative_filter_s; }));
    t.push_back(real("pid.velocity_feedforward", "mA/(m/s)", "finite", "feedforward gain on dx1d/dt (0 = plain PID)",
                     [](Scenario& s) -> double& { return s.baselines.pid.velocity_feedforward; }));
    t.push_back(choice<rt::AntiWindup>("pid.anti_windup",
                                       "anti-windup at the output limits +-controller.rated_current_mA",
                                       {{"back_calculation", rt::AntiWindup::BackCalculation},
                                        {"conditional", rt::AntiWindup::ConditionalIntegration},
                                        {"none", rt::AntiWindup::None}},
                                       [](Scenario& s) -> rt::AntiWindup& { return s.baselines.pid.anti_windup; }));
    t.push_back(real("pid.tracking_time_s", "s", "> 0", "tracking time constant Tt of back-calculation",
                     [](Scenario& s) -> double& { return s.baselines.pid.tracking_time_s; }));
    t.push_back(integer("ladrc.order", "-", "1, 2 or 3", "order n of linear ADRC (ESO of order n + 1)",
                        [](Scenario& s) -> int& { return s.baselines.ladrc.order; }));
    t.push_back(real("ladrc.controller_bandwidth_rad_s", "rad/s", "> 0", "controller bandwidth omega_c",
                     [](Scenario& s) -> double& { return s.baselines.ladrc.controller_bandwidth_rad_s; }));
    t.push_back(real("ladrc.observer_bandwidth_rad_s", "rad/s", "> 0",
                     "ESO bandwidth omega_o (discrete poles at exp(-omega_o Ts))",
                     [](Scenario& s) -> double& { return s.baselines.ladrc.observer_bandwidth_rad_s; }));
    t.push_back(real("ladrc.b0", "m/s^n per mA", "finite (<= 0: model default)",
                     "input gain b0 of the ESO; <= 0 takes K_q w_h^(n-1) of the nominal plant",
                     [](Scenario& s) -> double& { return s.baselines.ladrc.b0; }));
    t.push_back(boolean("ladrc.reference_feedforward", "use the reference derivatives r', .., r^(n)",
                        [](Scenario& s) -> bool& { return s.baselines.ladrc.reference_feedforward; }));
    return t;
  }();
  return table;
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t sub = prev[j - 1] + (std::tolower(a[i - 1]) == std::tolower(b[j - 1]) ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

const Field* find_field(const std::string& key) {
  for (const auto& f : fields()) {
    if (f.key == key) return &f;
  }
  return nullptr;
}

[[noreturn]] void unknown_key(const std::string& origin, const std::string& key) {
  const Field* best = nullptr;
  std::size_t best_d = ~std::size_t{0};
  for (const auto& f : fields()) {
    const std::size_t d = edit_distance(key, f.key);
    if (d < best_d) {
      best_d = d;
      best = &f;
    }
  }
  std::string msg = fmt::format("{}: unknown key '{}'", origin, key);
  if (best) msg += fmt::format("; did you mean '{}'?", best->key);
  throw ScenarioError(msg + " (`ehs keys` lists every key)");
}

std::string render(const Value& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  if (const double* d = std::get_if<double>(&v)) {
    if (std::isinf(*d)) return *d > 0 ? "inf" : "-inf";
    if (std::isnan(*d)) return "nan";
    std::string s = fmt::format("{}", *d);  // shortest round-trip representation
    if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
    return s;
  }
  std::ostringstream os;
  os << toml::value<std::string>(std::get<std::string>(v));
  return os.str();
}

// Converts a TOML node to the field's value type or throws naming the key.
Value to_value(const Field& f, const toml::node& node, const std::string& origin) {
  if (f.kind == Kind::Boolean) {
    const auto b = node.value_exact<bool>();
    if (!b) throw ScenarioError(fmt::format("{}: {} must be true or false", origin, f.key));
    return *b;
  }
  if (f.kind == Kind::Integer) {
    const auto i = node.value_exact<std::int64_t>();
    if (!i) throw ScenarioError(fmt::format("{}: {} must be an integer ({})", origin, f.key, f.rule));
    if (*i < std::numeric_limits<int>::min() || *i > std::numeric_limits<int>::max()) {
      throw ScenarioError(fmt::format("{}: {} = {} is out of range ({})", origin, f.key, *i, f.rule));
    }
    return *i;
  }
  if (f.kind == Kind::Text) {
    const auto s = node.value<std::string>();
    if (!s) throw ScenarioError(fmt::format("{}: {} must be a string ({})", origin, f.key, f.rule));
    if (!f.choices.empty() && std::find(f.choices.begin(), f.choices.end(), *s) == f.choices.end()) {
      throw ScenarioError(fmt::format("{}: {} = \"{}\" is not allowed; {}", origin, f.key, *s, f.rule));
    }
    return *s;
  }
  if (node.is_boolean() || !node.is_number()) {
    throw ScenarioError(fmt::format("{}: {} must be a number in {}", origin, f.key, f.unit));
  }
  return *node.value<double>();
}

struct Given {
  std::set<std::string> keys;
  [[nodiscard]] bool any_gain() const {
    for (const char* k : {"observer.l1", "observer.l2", "observer.l3", "observer.l4", "observer.epsilon"}) {
      if (keys.count(k)) return true;
    }
    return false;
  }
  [[nodiscard]] bool bandwidth() const { return keys.count("observer.bandwidth_rad_s") > 0; }
};

void flatten(const toml::table& t, const std::string& prefix, std::vector<std::pair<std::string, const toml::node*>>& out,
             const std::string& origin) {
  for (const auto& [k, node] : t) {
    if (prefix.empty() && k.str() == "montecarlo") continue;  // the Monte Carlo box: io/design.hpp reads it
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = node.as_table()) {
      flatten(*sub, key, out, origin);
    } else if (node.is_array() || node.is_array_of_tables()) {
      if (!find_field(key)) unknown_key(origin, key);
      throw ScenarioError(fmt::format("{}: {} must be a single value, not an array", origin, key));
    } else {
      out.emplace_back(key, &node);
    }
  }
}

void decide_observer_design(Scenario& s, const Given& file, const Given& set, const std::string& origin) {
  auto both = [&](const Given& g, const std::string& where) {
    if (g.any_gain() && g.bandwidth()) {
      throw ScenarioError(fmt::format(
          "{}: observer.bandwidth_rad_s and observer.l1..l4/epsilon are two ways to set the same gains; give one ({})",
          origin, where));
    }
  };
  both(file, "in the file");
  both(set, "in --set");
  if (set.any_gain()) s.observer_design = ObserverDesign::Gains;
  else if (set.bandwidth()) s.observer_design = ObserverDesign::Bandwidth;
  else if (file.any_gain()) s.observer_design = ObserverDesign::Gains;
  else s.observer_design = ObserverDesign::Bandwidth;
}

}  // namespace

rt::HgesoGains Scenario::resolved_observer() const {
  if (observer_design == ObserverDesign::Bandwidth) return rt::HgesoGains::from_bandwidth(observer_bandwidth_rad_s);
  return observer_gains;
}

namespace {
// The real-time core names its own struct fields; a scenario user needs the scenario key.
std::string rt_field_to_key(const std::string& e) {
  static const std::pair<const char*, const char*> kMap[] = {
      {"sample_time_s", "controller.sample_time_s"},   {"observer_bandwidth_rad_s", "observer.bandwidth_rad_s"},
      {"rated_current_mA", "controller.rated_current_mA"}, {"kappa", "controller.kappa"},
      {"law_lead_samples", "controller.law_lead_samples"}, {"fault_decay_s", "controller.fault_decay_s"},
      {"reinit_after_faults", "controller.reinit_after_faults"}, {"stroke_m", "sim.stroke_m"}};
  for (const auto& [field, key] : kMap) {
    const std::string f = std::string(field) + ":";
    if (e.rfind(f, 0) == 0) return key + e.substr(f.size() - 1);
  }
  return e;
}
}  // namespace

std::string Scenario::validate() const {
  if (name.empty() || name.find_first_of("/\\ \t") != std::string::npos) {
    return "scenario.name: must be non-empty without spaces or slashes (it names output files)";
  }
  if (observer_design == ObserverDesign::Bandwidth &&
      (!std::isfinite(observer_bandwidth_rad_s) || observer_bandwidth_rad_s <= 0.0)) {
    return "observer.bandwidth_rad_s: must be finite and > 0";
  }
  for (const std::string& e : {plant.validate(), uncertainty.validate(), uncertainty.apply(plant).validate(),
                               friction.validate(), load.validate(), controller.validate(), reference.validate(),
                               sim.validate()}) {
    if (!e.empty()) return e;
  }
  // The sampled settings are checked in every mode: a NaN is never a sensible setting.
  if (sampled.seed < 0) return "sim.seed: must be >= 0";
  if (!(sampled.sample_time_s > 0.0) || !std::isfinite(sampled.sample_time_s) ||
      sampled.sample_time_s > sim.duration_s) {
    return "controller.sample_time_s: must be finite, > 0 and <= sim.duration_s";
  }
  if (auto e = sampled_spec(*this).validate(); !e.empty()) return e;
  if (auto e = guard_params(*this).validate(); !e.empty()) return rt_field_to_key(e);
  // Every controller's own settings are checked whichever one runs: a file that `ehs compare`
  // runs with all of them must not fail on the third.
  if (auto e = proposed_controller_params(*this).validate(); !e.empty()) return rt_field_to_key(e);
  if (!(baselines.backstepping_observer_bandwidth_rad_s > 0.0) ||
      !std::isfinite(baselines.backstepping_observer_bandwidth_rad_s)) {
    return "backstepping.observer_bandwidth_rad_s: must be finite and > 0";
  }
  if (auto e = backstepping_params(*this).validate(); !e.empty()) {
    if (e.rfind("observer.", 0) == 0) return "backstepping.observer_" + e.substr(9);
    return e;
  }
  if (auto e = pid_params(*this).validate(); !e.empty()) return e;
  if (auto e = ladrc_params(*this).validate(); !e.empty()) return e;
  if (!compare_controllers.empty()) {
    try {
      (void)parse_controller_list(compare_controllers);
    } catch (const ScenarioError& e) {
      return std::string("compare.controllers: ") + e.what();
    }
    if (mode != SimMode::Sampled) return "compare.controllers: a comparison needs sim.mode = \"sampled\"";
  }
  if (is_backstepping(controller_type) && baselines.backstepping_pressure == rt::PressureSource::Sensor &&
      !sampled.pressure_sensor.enabled) {
    return "backstepping.pressure: \"sensor\" needs sensors.pressure.enabled = true (or use \"observer\")";
  }
  if (mode == SimMode::Continuous) {
    if (controller_type != ControllerType::Proposed) {
      return "controller.type: only \"proposed\" runs in sim.mode = \"continuous\"; baselines are sampled "
             "controllers (set sim.mode = \"sampled\")";
    }
    return resolved_observer().validate();
  }
  {
    const double k = sim.output_interval_s / sampled.sample_time_s;
    if (std::abs(k - std::round(k)) > 1e-9 * k) {
      return "sim.output_interval_s: in sim.mode = \"sampled\" it must be a whole multiple of controller.sample_time_s";
    }
  }
  if (observer_design == ObserverDesign::Gains) {
    return "observer.l1..l4/epsilon: these are the continuous HGESO (38) gains; in sim.mode = \"sampled\" the "
           "discrete observer is designed from observer.bandwidth_rad_s";
  }
  return {};
}

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ScenarioError("--set " + text + ": expected KEY=VALUE, e.g. --set controller.k4=0");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

Scenario parse_scenario(const std::string& toml_text, const std::string& origin,
                        const std::vector<Override>& overrides) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ScenarioError(fmt::format("{}:{}:{}: TOML syntax error: {}", origin, b.line, b.column, e.description()));
  }
  Scenario s;
  Given file, set;
  std::vector<std::pair<std::string, const toml::node*>> leaves;
  flatten(root, "", leaves, origin);
  for (const auto& [key, node] : leaves) {
    const Field* f = find_field(key);
    if (!f) unknown_key(origin, key);
    f->set(s, to_value(*f, *node, origin));
    file.keys.insert(key);
  }
  for (const auto& o : overrides) {
    const std::string where = "--set " + o.key;
    const Field* f = find_field(o.key);
    if (!f) unknown_key("--set", o.key);
    Value v;
    toml::table one;
    bool parsed = false;
    try {
      one = toml::parse("v = " + o.value);
      parsed = true;
    } catch (const toml::parse_error&) {
    }
    if (parsed && one.get("v")) {
      v = to_value(*f, *one.get("v"), where);
    } else if (f->kind == Kind::Text) {
      toml::table tmp;
      tmp.insert("v", o.value);
      v = to_value(*f, *tmp.get("v"), where);
    } else {
      throw ScenarioError(fmt::format("{}: '{}' is not a number ({} in {})", where, o.value, f->key, f->unit));
    }
    f->set(s, v);
    set.keys.insert(o.key);
  }
  decide_observer_design(s, file, set, origin);
  if (auto e = s.validate(); !e.empty()) throw ScenarioError(origin + ": " + e);
  return s;
}

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ScenarioError(fmt::format("{}: cannot open scenario file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path, overrides);
}

std::string to_toml(const Scenario& s) {
  // One [section] per first key component, in the order the sections first appear in the table.
  std::vector<std::string> order;
  std::map<std::string, std::string> body;
  for (const auto& f : fields()) {
    const bool gain_key = f.key.rfind("observer.l", 0) == 0 || f.key == "observer.epsilon";
    if (s.observer_design == ObserverDesign::Bandwidth && gain_key) continue;
    if (s.observer_design == ObserverDesign::Gains && f.key == "observer.bandwidth_rad_s") continue;
    const auto dot = f.key.find('.');
    const std::string sec = f.key.substr(0, dot);
    if (!body.count(sec)) order.push_back(sec);
    body[sec] += fmt::format("{} = {}\n", f.key.substr(dot + 1), render(f.get(s)));
  }
  std::string out = "# Fully resolved scenario written by ehs; `ehs run` of this file reproduces the run.\n";
  for (const auto& sec : order) out += "\n[" + sec + "]\n" + body[sec];
  return out;
}

std::vector<KeyInfo> scenario_keys() {
  const Scenario defaults;
  std::vector<KeyInfo> keys;
  for (const auto& f : fields()) keys.push_back({f.key, f.unit, f.rule, f.meaning, render(f.get(defaults))});
  return keys;
}

std::string keys_markdown() {
  std::string md =
      "# Scenario keys\n\nGenerated by `ehs keys` from the one table that also drives the loader and `--set`.\n"
      "SI units, valve current in mA. Unknown keys are errors.\n\n"
      "| key | unit | default | rule | meaning |\n|---|---|---|---|---|\n";
  for (const auto& k : scenario_keys()) {
    md += fmt::format("| `{}` | {} | `{}` | {} | {} |\n", k.key, k.unit, k.default_value, k.rule, k.meaning);
  }
  return md;
}

sim::SampledLoopSpec sampled_spec(const Scenario& s) {
  sim::SampledLoopSpec spec;
  spec.nominal = s.plant;
  spec.true_params = s.uncertainty.apply(s.plant);
  spec.friction = s.friction;
  spec.load = s.load;
  spec.duration_s = s.sim.duration_s;
  spec.computation_delay = s.sampled.computation_delay;
  spec.position_sensor = s.sampled.position_sensor;
  spec.pressure_sensor = s.sampled.pressure_sensor;
  spec.valve_drive = s.sampled.valve_drive;
  spec.spool = s.sampled.spool;
  spec.seed = static_cast<std::uint64_t>(s.sampled.seed);
  spec.stroke_m = s.sim.stroke_m;
  spec.integration.rel_tol = s.sim.rel_tol;
  spec.integration.abs_tol = s.sim.abs_tol;
  spec.integration.method = s.sampled.integrator;
  return spec;
}

rt::HgesoControllerParams proposed_controller_params(const Scenario& s) {
  rt::HgesoControllerParams p;
  p.plant = s.plant;
  p.gains = s.controller;
  p.reference = s.reference;
  p.sample_time_s = s.sampled.sample_time_s;
  p.observer_bandwidth_rad_s = s.observer_bandwidth_rad_s;
  p.rated_current_mA = s.sampled.rated_current_mA;
  p.stroke_m = s.sim.stroke_m;
  p.kappa = s.sampled.kappa;
  p.law_lead_samples = s.sampled.law_lead_samples;
  p.fault_decay_s = s.sampled.fault_decay_s;
  p.reinit_after_faults = s.sampled.reinit_after_faults;
  return p;
}

bool is_backstepping(ControllerType t) noexcept {
  return t == ControllerType::Backstepping || t == ControllerType::Backstepping1kHz ||
         t == ControllerType::BacksteppingTuned;
}

const char* controller_type_name(ControllerType t) noexcept {
  for (const auto& [n, v] : controller_type_map()) {
    if (v == t) return n.c_str();
  }
  return "?";
}

ControllerType parse_controller_type(const std::string& name) {
  std::vector<std::string> names;
  for (const auto& [n, v] : controller_type_map()) {
    if (n == name) return v;
    names.push_back(n);
  }
  throw ScenarioError(fmt::format("unknown controller '{}': must be one of: {}", name, fmt::join(names, ", ")));
}

std::vector<ControllerType> parse_controller_list(const std::string& list) {
  std::vector<ControllerType> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    if (b == std::string::npos) throw ScenarioError("controllers: empty name in '" + list + "'");
    const ControllerType t = parse_controller_type(item.substr(b, e - b + 1));
    for (ControllerType u : out) {
      if (u == t) throw ScenarioError(fmt::format("controllers: '{}' is listed twice", controller_type_name(t)));
    }
    out.push_back(t);
  }
  if (out.empty()) throw ScenarioError("controllers: name at least one controller");
  return out;
}

rt::SampleGuardParams guard_params(const Scenario& s) {
  rt::SampleGuardParams g;
  g.sample_time_s = s.sampled.sample_time_s;
  g.stroke_m = s.sim.stroke_m;
  g.rated_current_mA = s.sampled.rated_current_mA;
  g.fault_decay_s = s.sampled.fault_decay_s;
  g.reinit_after_faults = s.sampled.reinit_after_faults;
  return g;
}

rt::ConventionalBacksteppingParams backstepping_params(const Scenario& s) {
  rt::ConventionalBacksteppingParams p;
  p.plant = s.plant;
  p.gains = s.baselines.backstepping;
  p.reference = s.reference;
  p.sample_time_s = s.sampled.sample_time_s;
  p.velocity_filter_rad_s = s.baselines.backstepping_velocity_filter_rad_s;
  p.pressure_source = s.baselines.backstepping_pressure;
  p.observer.sample_time_s = s.sampled.sample_time_s;
  p.observer.bandwidth_rad_s = s.baselines.backstepping_observer_bandwidth_rad_s;
  p.rated_current_mA = s.sampled.rated_current_mA;
  p.stroke_m = s.sim.stroke_m;
  p.fault_decay_s = s.sampled.fault_decay_s;
  p.reinit_after_faults = s.sampled.reinit_after_faults;
  if (s.controller_type == ControllerType::Backstepping1kHz) return rt::sampled_1khz_variant(p);
  if (s.controller_type == ControllerType::BacksteppingTuned) return rt::tuned_1khz_variant(p);
  return p;
}

rt::PidControllerParams pid_params(const Scenario& s) {
  rt::PidControllerParams p;
  p.pid = s.baselines.pid;
  p.pid.sample_time_s = s.sampled.sample_time_s;
  p.pid.output_min = -s.sampled.rated_current_mA;
  p.pid.output_max = s.sampled.rated_current_mA;
  p.reference = s.reference;
  p.guard = guard_params(s);
  return p;
}

rt::LadrcControllerParams ladrc_params(const Scenario& s) {
  rt::LadrcControllerParams p;
  p.plant = s.plant;
  p.ladrc = s.baselines.ladrc;
  p.ladrc.sample_time_s = s.sampled.sample_time_s;
  p.reference = s.reference;
  p.guard = guard_params(s);
  return p;
}

sim::ContinuousLoopSpec continuous_spec(const Scenario& s) {
  sim::ContinuousLoopSpec spec;
  spec.nominal = s.plant;
  spec.true_params = s.uncertainty.apply(s.plant);
  spec.friction = s.friction;
  spec.load = s.load;
  spec.observer = s.resolved_observer();
  spec.controller = s.controller;
  spec.reference = s.reference;
  return spec;
}

}  // namespace ehs::io

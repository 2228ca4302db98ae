// The registry of sampled controllers (controllers.hpp): one row per controller.type.
#include "ehs/io/controllers.hpp"

#include <fmt/format.h>

#include <array>
#include <sstream>
#include <stdexcept>

#include "ehs/io/scenario.hpp"
#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/p_velocity_ff.hpp"
#include "ehs/rt/pid.hpp"

namespace ehs::io {
namespace {

// A row's factory and check from its parameter assembly: Params (*assemble)(const Scenario&).
template <class Controller, auto assemble>
std::unique_ptr<rt::AxisController> make(const Scenario& s) {
  try {
    return std::make_unique<Controller>(assemble(s));
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(fmt::format("controller.type = \"{}\": {}", s.controller.type, e.what()));
  }
}
template <auto assemble>
std::string check(const Scenario& s) {
  return assemble(s).validate();
}

rt::ConventionalBacksteppingParams backstepping_1khz(const Scenario& s) {
  return rt::sampled_1khz_variant(backstepping_params(s));
}
rt::ConventionalBacksteppingParams backstepping_tuned(const Scenario& s) {
  return rt::tuned_1khz_variant(backstepping_params(s));
}

std::string needs_pressure_sensor(const Scenario& s) {
  if (s.backstepping.pressure == rt::PressureSource::Sensor && !s.sensors.pressure.enabled) {
    return fmt::format("backstepping.pressure: \"sensor\" needs sensors.pressure.enabled = true for controller.type = "
                       "\"{}\" (or use \"observer\")",
                       s.controller.type);
  }
  return {};
}

rt::PVelocityFfControllerParams p_vff_params(const Scenario& s) {
  return {s.axis, s.plant, s.p_vff, s.reference};
}

constexpr std::array kRows{
    ControllerRow{"proposed", "the paper's method: discrete HGESO (38) + backstepping (55) with the nonlinear gain (13)",
                  "controller, observer, plant, reference, axis", make<rt::HgesoBacksteppingController, proposed_controller_params>,
                  check<proposed_controller_params>, true, true},
    ControllerRow{"backstepping", "the baseline (72) with the printed gains", "backstepping, plant, reference, axis",
                  make<rt::ConventionalBackstepping, backstepping_params>, check<backstepping_params>, false, true, needs_pressure_sensor},
    ControllerRow{"backstepping_1khz", "(72) for a 1 kHz loop: k2b = 1500, velocity filter 300 rad/s",
                  "backstepping, plant, reference, axis", make<rt::ConventionalBackstepping, backstepping_1khz>,
                  check<backstepping_1khz>, false, false, needs_pressure_sensor},
    ControllerRow{"backstepping_tuned", "(72) for a 1 kHz loop with a working integral (also k0b = 1e5)",
                  "backstepping, plant, reference, axis", make<rt::ConventionalBackstepping, backstepping_tuned>,
                  check<backstepping_tuned>, false, false, needs_pressure_sensor},
    ControllerRow{"pid", "PID with a filtered derivative and anti-windup", "pid, reference, axis",
                  make<rt::PidController, pid_params>, check<pid_params>, false, true},
    ControllerRow{"ladrc", "linear ADRC of order 1-3 (discrete current-estimator ESO)", "ladrc, plant, reference, axis",
                  make<rt::LadrcController, ladrc_params>, check<ladrc_params>, false, true},
    ControllerRow{"p_vff", "P + velocity feedforward through the nominal flow gain (the industrial position loop)",
                  "p_vff, plant, reference, axis", make<rt::PVelocityFfController, p_vff_params>, check<p_vff_params>,
                  false, false},
};

constexpr auto kNames = [] {
  std::array<std::string_view, kRows.size()> n{};
  for (std::size_t i = 0; i < kRows.size(); ++i) n[i] = kRows[i].name;
  return n;
}();

}  // namespace

std::span<const std::string_view> controller_names() noexcept { return kNames; }
std::span<const ControllerRow> controllers() noexcept { return kRows; }

const ControllerRow& controller(std::string_view name) {
  for (const auto& r : kRows) {
    if (r.name == name) return r;
  }
  throw ScenarioError(fmt::format("unknown controller '{}': must be {}", name, param::Names{kNames}.text()));
}

bool is_backstepping(std::string_view type) noexcept { return type.rfind("backstepping", 0) == 0; }

std::vector<std::string> parse_controller_list(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    if (b == std::string::npos) throw ScenarioError("controllers: empty name in '" + list + "'");
    const std::string name(controller(item.substr(b, e - b + 1)).name);
    for (const auto& u : out) {
      if (u == name) throw ScenarioError(fmt::format("controllers: '{}' is listed twice", name));
    }
    out.push_back(name);
  }
  if (out.empty()) throw ScenarioError("controllers: name at least one controller");
  return out;
}

std::string default_comparison() {
  std::string s;
  for (const auto& r : kRows) {
    if (r.default_compared) s += (s.empty() ? "" : ",") + std::string(r.name);
  }
  return s;
}

std::unique_ptr<rt::AxisController> make_controller(const Scenario& s) {
  if (auto e = s.validate(); !e.empty()) throw ScenarioError(s.name + ": " + e);
  return controller(s.controller.type).make(s);
}

}  // namespace ehs::io

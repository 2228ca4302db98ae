// SPDX-License-Identifier: BSD-3-Clause
// Messages for keys that are not in the schema: the renamed-key table and "did you mean".
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <utility>

#include "scenario_paths.hpp"

namespace ehs::scenario {
namespace detail {

// Keys that were renamed when the shared axis settings became one section.
constexpr std::pair<const char*, const char*> kRenamed[] = {
    {"controller.sample_time_s", "axis.sample_time_s"},
    {"controller.rated_current_mA", "axis.rated_current_mA"},
    {"controller.fault_decay_s", "axis.fault_decay_s"},
    {"controller.reinit_after_faults", "axis.reinit_after_faults"},
    {"sim.stroke_m", "axis.stroke_m"},
    {"actuator.spool_order", "actuator.spool.order"},
    {"actuator.spool_bandwidth_Hz", "actuator.spool.bandwidth_Hz"},
    {"actuator.spool_damping", "actuator.spool.damping"},
};

[[noreturn]] void unknown_key(const std::string& origin, const std::string& key) {
  for (const auto& [old_key, new_key] : kRenamed) {
    if (key == old_key) {
      throw ScenarioError(fmt::format("{}: key '{}' was renamed to '{}'", origin, key, new_key));
    }
  }
  std::vector<std::string> names;
  for (const auto& k : default_keys().keys) names.push_back(k.key);
  throw ScenarioError(fmt::format("{}: unknown key '{}'; did you mean '{}'? (`ehs keys` lists every key)", origin,
                                  key, nearest_name(key, names).name));
}

}  // namespace detail


NearestName nearest_name(const std::string& s, const std::vector<std::string>& names) {
  const param::Nearest n = param::nearest(s, names);
  return {n.name, n.distance};
}

}  // namespace ehs::scenario

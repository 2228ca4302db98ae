// SPDX-License-Identifier: BSD-3-Clause
// Keys that are not in the schema: the renamed-key table (the reader names the new key) and
// "did you mean".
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

config::KnownNames known_names() { return {default_keys(), kRenamed}; }

}  // namespace detail

NearestName nearest_name(const std::string& s, const std::vector<std::string>& names) {
  const param::Nearest n = param::nearest(s, names);
  return {n.name, n.distance};
}

}  // namespace ehs::scenario

// Messages for keys that are not in the schema: the renamed-key table and "did you mean".
#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <utility>

#include "scenario_paths.hpp"

namespace ehs::io {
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

namespace {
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
}  // namespace

NearestName nearest_name(const std::string& s, const std::vector<std::string>& names) {
  std::string best;
  std::size_t best_d = ~std::size_t{0};
  for (const auto& n : names) {
    const std::size_t d = edit_distance(s, n);
    if (d < best_d) {
      best_d = d;
      best = n;
    }
  }
  return {best, best_d};
}

}  // namespace ehs::io

// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: `--set` strings. The bytes are split at NUL into up to four KEY=VALUE texts; each
// goes through scenario::parse_override, then all are applied to the shipped fig1 scenario by
// scenario::parse_scenario, as `ehs run --set ...` does. Bad input must end in scenario::ScenarioError.
// Checked as well: scenario::parse_override_value of each value never throws anything else, and an
// accepted scenario's resolved text loads again to the same text.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ehs/scenario/scenario.hpp"
#include "ehs/scenario/toml_limits.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string base = ehs::fuzz::read_source_file("scenarios/paper/experiment_1khz.toml");
  const std::string all(reinterpret_cast<const char*>(data), size);
  std::vector<ehs::scenario::Override> overrides;
  std::size_t start = 0;
  while (start <= all.size() && overrides.size() < 4) {
    const std::size_t end = std::min(all.find('\0', start), all.size());
    const std::string one = all.substr(start, end - start);
    start = end + 1;
    try {
      overrides.push_back(ehs::scenario::parse_override(one));
    } catch (const ehs::scenario::ScenarioError&) {
      continue;
    }
    try {
      (void)ehs::scenario::parse_override_value(overrides.back().key, overrides.back().value);
    } catch (const ehs::scenario::ScenarioError&) {
    }
  }
  if (overrides.empty()) return 0;
  ehs::scenario::Scenario s;
  try {
    s = ehs::scenario::parse_scenario(base, "experiment_1khz.toml", overrides);
  } catch (const ehs::scenario::ScenarioError&) {
    return 0;
  }
  const std::string resolved = ehs::scenario::to_toml(s);
  try {
    EHS_FUZZ_CHECK(ehs::scenario::to_toml(ehs::scenario::parse_scenario(resolved, "resolved.toml")) == resolved,
                   "to_toml does not round-trip");
  } catch (const ehs::scenario::ScenarioError& e) {
    EHS_FUZZ_CHECK(false, "the resolved scenario does not load: %s", e.what());
  }
  return 0;
}

// SPDX-License-Identifier: BSD-3-Clause
// Reading scenario files and --set overrides with the one reader of both doors
// (ehs/config/key_reader.hpp): the values are assigned to the described fields by key path, the
// messages prefixed by the file name or "--set"; no key is spelled here. Writing: scenario_keys.cpp.
#include <fmt/format.h>

#include <map>
#include <set>
#include <string_view>
#include <utility>
#include <variant>

#include "ehs/scenario/input_file.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/scenario/toml_limits.hpp"
#include "scenario_paths.hpp"

namespace ehs::scenario {
namespace {

using namespace detail;

// The tables other loaders own.
bool is_foreign(std::string_view top) {
  for (const char* f : kForeignSections) {
    if (top == f) return true;
  }
  return false;
}

// The overrides on s (the observer design decided again by what they name).
void apply_to(Scenario& s, const std::vector<Override>& overrides) {
  auto given = given_overrides(overrides, known_names());
  const std::set<std::string> applied = config::assign_values(s, given);
  config::decide_observer_design(s.observer, applied, "--set");
}

Scenario read(const std::string& toml_text, const std::string& origin, const std::vector<Override>& overrides) {
  config::Leaves leaves;
  try {
    leaves = config::read_toml(toml_text, origin, is_foreign, origin);
  } catch (const config::TomlSyntaxError& e) {
    throw ScenarioError(fmt::format("{}:{}:{}: TOML syntax error: {}", origin, e.line, e.column, e.what()));
  }
  config::check_names(leaves, known_names(), origin);
  Scenario s;
  const std::set<std::string> in_file = config::assign_values(s, leaves.values);
  config::decide_observer_design(s.observer, in_file, origin);
  apply_to(s, overrides);
  return s;
}

}  // namespace

config::GivenValues given_overrides(const std::vector<Override>& overrides, const config::KnownNames& known) {
  config::GivenValues given;  // a later override of the same key wins
  for (const auto& o : overrides) {
    const std::string where = "--set";
    const param::KeyEntry* k = known.find(o.key);
    if (!k) known.unknown_key(where, o.key);
    // One TOML value, or a bare word for a text setting (toml_limits.hpp).
    const OverrideValue parsed = parse_override_value(o.key, o.value);
    if (parsed.kind == OverrideValue::Kind::Raw && k->kind != param::KeyKind::Choice && k->kind != param::KeyKind::Text) {
      throw ScenarioError(
          fmt::format("{}: {}: '{}' is not a {} (in {})", where, o.key, o.value, kind_name(k->kind), k->unit));
    }
    config::GivenValue::Value v = o.value;
    if (parsed.kind != OverrideValue::Kind::Raw) {
      std::visit([&v](const auto& x) { v = x; }, parsed.value);
    }
    given[o.key] = config::given_value(std::move(v), where);
  }
  return given;
}

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ScenarioError("--set " + text + ": expected KEY=VALUE, e.g. --set controller.k4=0");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

void apply_overrides(Scenario& s, const std::vector<Override>& overrides) {
  try {
    apply_to(s, overrides);
  } catch (const config::ConfigError& e) {
    throw ScenarioError(e.what());  // the reader's message, located at --set
  }
  if (auto e = s.validate(); !e.empty()) throw ScenarioError(e);
}

Scenario parse_scenario(const std::string& toml_text, const std::string& origin, const std::vector<Override>& overrides) {
  if (auto e = check_toml_limits(toml_text, origin); !e.empty()) throw ScenarioError(e);
  Scenario s;
  try {
    s = read(toml_text, origin, overrides);
  } catch (const config::ConfigError& e) {
    throw ScenarioError(e.what());  // the reader's message, located at the file or --set
  }
  if (auto e = s.validate(); !e.empty()) throw ScenarioError(origin + ": " + e);
  return s;
}

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides) {
  return parse_scenario(read_scenario_text(path), path, overrides);
}

}  // namespace ehs::scenario

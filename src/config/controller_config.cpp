// SPDX-License-Identifier: BSD-3-Clause
// Reading a controller configuration (controller_config.hpp): a TOML or JSON text is turned into
// its leaves, which the one reader of both doors (key_reader.hpp) checks and assigns to the
// described fields; keys() is the one lister's (describe_walk.hpp). The controllers of a
// configuration are in config_controllers.cpp.
#include "ehs/config/controller_config.hpp"
#include "ehs/config/key_reader.hpp"
#include "ehs/config/toml_depth.hpp"
#include "ehs/model/describe_walk.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace ehs::config {
namespace {

// Every key of a default configuration (and its sections), described once.
const param::KeyLister& described() {
  static const param::KeyLister l = [] {
    param::KeyLister x;
    const ControllerConfig c;
    param::describe(c, x);
    return x;
  }();
  return l;
}

// The simulation's sections, and the own sections of the registry's controllers this library
// does not create (controller_rows.hpp).
bool is_simulation_section(std::string_view s) {
  const auto in = [s](const auto& names) { return std::find(names.begin(), names.end(), s) != names.end(); };
  return in(kSimulationSections) || in(kSimulationOnlySections);
}

ControllerConfig from_leaves(Leaves leaves) {
  check_names(leaves, KnownNames{described()}, "");
  ControllerConfig c;
  const std::set<std::string> applied = assign_values(c, leaves.values);
  decide_observer_design(c.observer, applied, "");
  if (auto e = validate(c); !e.empty()) throw ConfigError(e);
  return c;
}

// A JSON document's leaves, as its TOML twin would give them (null is refused; integers stay
// integers; "inf", "-inf", "nan" stand for what JSON cannot write). A configuration nests two
// levels (section.key); deeper input is refused before recursing. The skipped sections are walked
// (a null in them is refused too) but left out.
constexpr int kMaxJsonDepth = 8;
void json_leaves(const nlohmann::json& j, const std::string& key, int depth, bool skipped, Leaves& out) {
  using nlohmann::json;
  if (depth > kMaxJsonDepth) throw ConfigError(key + ": nested too deeply (a configuration is section.key)");
  GivenValue::Value v;
  switch (j.type()) {
    case json::value_t::object:
      if (!key.empty() && !skipped) out.tables.push_back(key);
      for (const auto& [k, sub] : j.items()) {
        const bool skip = skipped || (key.empty() && (is_simulation_section(k) || k == "units"));
        json_leaves(sub, key.empty() ? k : key + "." + k, depth + 1, skip, out);
      }
      return;
    case json::value_t::array:
      if (!skipped) out.arrays.push_back(key);
      return;
    case json::value_t::string: {
      const auto t = j.get<std::string>();
      if (t == "inf") v = std::numeric_limits<double>::infinity();
      else if (t == "-inf") v = -std::numeric_limits<double>::infinity();
      else if (t == "nan") v = std::numeric_limits<double>::quiet_NaN();
      else v = t;
      break;
    }
    case json::value_t::boolean: v = j.get<bool>(); break;
    case json::value_t::number_integer: v = j.get<std::int64_t>(); break;
    case json::value_t::number_unsigned: {
      const auto u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        v = static_cast<double>(u);
      } else {
        v = static_cast<std::int64_t>(u);
      }
      break;
    }
    case json::value_t::number_float: v = j.get<double>(); break;
    default: throw ConfigError(key + ": must be a number, a string or true/false (got " + j.dump() + ")");
  }
  if (!skipped) out.values.emplace(key, given_value(std::move(v), ""));
}

}  // namespace

namespace {
constexpr std::size_t kMaxConfigBytes = 1024 * 1024;  // as a scenario (ehs/scenario/toml_limits.hpp)
constexpr int kMaxConfigDepth = 16;
}  // namespace

ControllerConfig parse_toml(std::string_view text) {
  // Bounded before toml++ sees it: its recursion on a deeply dotted key or header overflows the stack.
  if (text.size() > kMaxConfigBytes) {
    throw ConfigError("the text is " + std::to_string(text.size()) + " bytes, more than the limit of " +
                      std::to_string(kMaxConfigBytes) + " bytes of a configuration");
  }
  if (const TomlDepth d = toml_nesting_depth(text, kMaxConfigDepth + 1); d.depth > kMaxConfigDepth) {
    throw ConfigError(std::to_string(d.line) + ": nesting deeper than " + std::to_string(kMaxConfigDepth) +
                      " levels (table headers, dotted keys, arrays and inline tables; configuration keys have 2), "
                      "refused before parsing");
  }
  Leaves leaves;
  try {
    leaves = read_toml(text, "config", is_simulation_section, "");
  } catch (const TomlSyntaxError& e) {
    throw ConfigError(std::to_string(e.line) + ":" + std::to_string(e.column) + ": TOML syntax error: " + e.what());
  }
  return from_leaves(std::move(leaves));
}

ControllerConfig parse_json(std::string_view text) {
  if (text.size() > kMaxConfigBytes) {
    throw ConfigError("JSON: the text is " + std::to_string(text.size()) + " bytes, more than the limit of " +
                      std::to_string(kMaxConfigBytes) + " bytes of a configuration");
  }
  nlohmann::json j;
  try {
    // The depth is bounded while parsing (the conversion to a table below recurses).
    j = nlohmann::json::parse(text.begin(), text.end(), [](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
      if (depth > kMaxConfigDepth) {
        throw ConfigError("JSON: nesting deeper than " + std::to_string(kMaxConfigDepth) +
                          " levels (configuration keys have 2), refused");
      }
      return true;
    });
  } catch (const nlohmann::json::parse_error& e) {
    throw ConfigError(std::string("JSON syntax error: ") + e.what());
  }
  if (!j.is_object()) throw ConfigError("JSON: the configuration must be an object of sections");
  Leaves leaves;
  json_leaves(j, "", 0, false, leaves);
  return from_leaves(std::move(leaves));
}

std::vector<KeyValue> keys(const ControllerConfig& c) {
  param::KeyLister l;
  param::describe(c, l);
  std::vector<KeyValue> out;
  for (const auto& k : l.keys) {
    if (c.observer.use_gains ? k.key == "observer.bandwidth_rad_s" : param::is_observer_gain_key(k.key)) continue;
    using K = param::KeyKind;
    switch (k.kind) {
      case K::Number: out.push_back({k.key, k.unit, k.rule, param::format_number(k.number), KeyValue::Kind::Number}); break;
      case K::Integer: out.push_back({k.key, k.unit, k.rule, std::to_string(k.integer), KeyValue::Kind::Integer}); break;
      case K::Boolean: out.push_back({k.key, k.unit, k.rule, k.flag ? "true" : "false", KeyValue::Kind::Boolean}); break;
      case K::Choice:
      case K::Text: out.push_back({k.key, k.unit, k.rule, k.text, KeyValue::Kind::Text}); break;
    }
  }
  return out;
}

}  // namespace ehs::config

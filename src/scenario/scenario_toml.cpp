// SPDX-License-Identifier: BSD-3-Clause
// Reading scenario files and --set overrides: the TOML values are assigned to the described
// fields by key path (scenario_paths.hpp); no key is spelled here. Writing: scenario_keys.cpp.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "ehs/scenario/input_file.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/scenario/toml_limits.hpp"
#include "scenario_paths.hpp"

namespace ehs::scenario {
namespace {

using namespace detail;

bool is_foreign(const std::string& path) {
  for (const char* f : kForeignSections) {
    const std::string p(f);
    if (path == p || path.rfind(p + ".", 0) == 0) return true;
  }
  return false;
}

// A value to assign to the field `key`, and where it came from (for messages).
struct Given {
  const toml::node* node;
  std::string where;
};

// Assigns every given value to its field, converting the TOML value to the field's type or
// throwing a message that names the key, the rule and the value.
class Assigner : public PathVisitor<Assigner> {
 public:
  Assigner(std::map<std::string, Given>& given, std::set<std::string>& applied) : given_(given), applied_(applied) {}

  void number(double& x, const Info& i, const param::Range& r) {
    const Given* g = take(i);
    if (!g) return;
    if (g->node->is_boolean() || !g->node->is_number()) {
      fail(*g, i, fmt::format("must be a number in {} ({})", i.unit, r.text()));
    }
    x = *g->node->value<double>();
  }
  template <class Int>
  void integer(Int& x, const Info& i, const param::Range& r) {
    const Given* g = take(i);
    if (!g) return;
    const auto v = g->node->value_exact<std::int64_t>();
    if (!v) fail(*g, i, fmt::format("must be an integer ({})", r.text(true)));
    if (*v < std::numeric_limits<Int>::min() || *v > std::numeric_limits<Int>::max() ||
        !r.ok(static_cast<double>(*v))) {
      fail(*g, i, fmt::format("must be {} (got {})", r.text(true), *v));
    }
    x = static_cast<Int>(*v);
  }
  void flag(bool& b, const Info& i) {
    const Given* g = take(i);
    if (!g) return;
    const auto v = g->node->value_exact<bool>();
    if (!v) fail(*g, i, "must be true or false");
    b = *v;
  }
  template <class E>
  void choice(E& e, const Info& i, const param::Choices<E>& c) {
    const Given* g = take(i);
    if (!g) return;
    const std::string s = text_of(*g, i, c.text());
    if (!c.parse(s, e)) fail(*g, i, fmt::format("\"{}\" is not allowed; {}", s, c.text()));
  }
  void text(std::string& s, const Info& i, param::TextRule r) {
    const Given* g = take(i);
    if (!g) return;
    s = text_of(*g, i, param::text_rule_text(r));
  }
  void keyword(std::string& s, const Info& i, const param::Names& n) {
    const Given* g = take(i);
    if (!g) return;
    s = text_of(*g, i, n.text());
    if (!n.contains(s)) {
      std::vector<std::string> names(n.items.begin(), n.items.end());
      fail(*g, i, fmt::format("\"{}\" is not allowed; {} (did you mean \"{}\"?)", s, n.text(), nearest_name(s, names).name));
    }
  }

 private:
  const Given* take(const Info& i) {
    key_ = key_of(i);
    const auto it = given_.find(key_);
    if (it == given_.end()) return nullptr;
    applied_.insert(key_);
    current_ = it->second;
    given_.erase(it);
    return &current_;
  }
  std::string text_of(const Given& g, const Info& i, const std::string& rule) {
    const auto s = g.node->value_exact<std::string>();
    if (!s) fail(g, i, fmt::format("must be a string ({})", rule));
    return *s;
  }
  [[noreturn]] void fail(const Given& g, const Info&, const std::string& what) {
    // The offending value, as written (unless the message already shows it).
    std::string got;
    if (what.find("(got ") == std::string::npos && what.find("is not allowed") == std::string::npos) {
      std::ostringstream os;
      g.node->visit([&os](const auto& n) { os << n; });
      got = " (got " + os.str() + ")";
    }
    throw ScenarioError(fmt::format("{}: {}: {}{}", g.where, key_, what, got));
  }
  std::map<std::string, Given>& given_;
  std::set<std::string>& applied_;
  std::string key_;
  Given current_{nullptr, {}};
};

// Flattens a TOML table into leaf keys; records every table path (also empty ones).
void flatten(const toml::table& t, const std::string& prefix, std::map<std::string, Given>& out,
             std::vector<std::string>& tables, const std::string& origin) {
  for (const auto& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (prefix.empty() && is_foreign(key)) continue;
    if (const auto* sub = node.as_table()) {
      tables.push_back(key);
      flatten(*sub, key, out, tables, origin);
    } else if (node.is_array() || node.is_array_of_tables()) {
      if (!find_key(key)) unknown_key(origin, key);
      throw ScenarioError(fmt::format("{}: {} must be a single value, not an array", origin, key));
    } else {
      out.emplace(key, Given{&node, origin});
    }
  }
}

void check_tables(const std::vector<std::string>& tables, const std::string& origin) {
  const auto& sections = default_keys().sections;
  for (const auto& t : tables) {
    if (std::find(sections.begin(), sections.end(), t) != sections.end()) continue;
    if (find_key(t)) continue;  // a key written as a table: reported as a wrong value type below
    throw ScenarioError(fmt::format("{}: unknown section [{}]; did you mean [{}]? (`ehs keys` lists every key)", origin,
                                    t, nearest_name(t, sections).name));
  }
}


// The observer is designed from its bandwidth or given by its gains: whichever the input names
// (--set over the file); naming both in one place is an error.
void decide_observer_design(Scenario& s, const std::set<std::string>& keys, const std::string& where) {
  const bool gains = std::any_of(keys.begin(), keys.end(), is_gain_key);
  const bool bandwidth = keys.count("observer.bandwidth_rad_s") > 0;
  if (gains && bandwidth) {
    throw ScenarioError(fmt::format(
        "{}: observer.bandwidth_rad_s and observer.l1..l4/epsilon are two ways to set the same gains; give one",
        where));
  }
  if (gains) s.observer.use_gains = true;
  if (bandwidth) s.observer.use_gains = false;
}

// Each override as a TOML value of its own little document (kept alive in `docs`).
std::map<std::string, Given> override_values(const std::vector<Override>& overrides, std::vector<toml::table>& docs) {
  std::map<std::string, Given> given;
  docs.reserve(overrides.size());
  for (const auto& o : overrides) {
    const std::string where = "--set";
    const KeyRecord* k = find_key(o.key);
    if (!k) unknown_key("--set", o.key);
    // One TOML value, or a bare word for a text setting (toml_limits.hpp).
    const OverrideValue parsed = parse_override_value(o.key, o.value);
    if (parsed.kind == OverrideValue::Kind::Raw && k->kind != Kind::Choice && k->kind != Kind::Text) {
      throw ScenarioError(fmt::format("{}: {}: '{}' is not a {} (in {})", where, o.key, o.value, kind_name(k->kind), k->unit));
    }
    toml::table one;
    if (parsed.kind == OverrideValue::Kind::Raw) {
      one.insert("v", o.value);
    } else {
      std::visit([&one](const auto& x) { one.insert("v", x); }, parsed.value);
    }
    docs.push_back(std::move(one));
    given[o.key] = Given{docs.back().get("v"), where};
  }
  return given;
}

void assign(Scenario& s, std::map<std::string, Given>& given, std::set<std::string>& applied) {
  Assigner a(given, applied);
  param::describe(s, a);
}

}  // namespace

Override parse_override(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw ScenarioError("--set " + text + ": expected KEY=VALUE, e.g. --set controller.k4=0");
  }
  return {text.substr(0, eq), text.substr(eq + 1)};
}

void apply_overrides(Scenario& s, const std::vector<Override>& overrides) {
  std::vector<toml::table> docs;
  auto given = override_values(overrides, docs);
  std::set<std::string> applied;
  assign(s, given, applied);
  decide_observer_design(s, applied, "--set");
  if (auto e = s.validate(); !e.empty()) throw ScenarioError(e);
}

Scenario parse_scenario(const std::string& toml_text, const std::string& origin, const std::vector<Override>& overrides) {
  if (auto e = check_toml_limits(toml_text, origin); !e.empty()) throw ScenarioError(e);
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ScenarioError(fmt::format("{}:{}:{}: TOML syntax error: {}", origin, b.line, b.column, e.description()));
  }
  std::map<std::string, Given> given;
  std::vector<std::string> tables;
  flatten(root, "", given, tables, origin);
  check_tables(tables, origin);
  for (const auto& [key, g] : given) {
    if (!find_key(key)) unknown_key(origin, key);
  }
  Scenario s;
  std::set<std::string> in_file;
  assign(s, given, in_file);
  decide_observer_design(s, in_file, origin);
  std::vector<toml::table> docs;
  auto set_values = override_values(overrides, docs);
  std::set<std::string> in_set;
  assign(s, set_values, in_set);
  decide_observer_design(s, in_set, "--set");
  if (auto e = s.validate(); !e.empty()) throw ScenarioError(origin + ": " + e);
  return s;
}

Scenario load_scenario(const std::string& path, const std::vector<Override>& overrides) {
  return parse_scenario(read_scenario_text(path), path, overrides);
}

}  // namespace ehs::scenario

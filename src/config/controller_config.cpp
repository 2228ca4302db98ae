// SPDX-License-Identifier: BSD-3-Clause
// Reading a controller configuration (controller_config.hpp): a TOML or JSON text is turned into
// one toml::table, whose leaves are assigned to the fields by walking the descriptions. The
// controllers of a configuration are in config_controllers.cpp.
#include "ehs/config/controller_config.hpp"
#include "ehs/config/toml_depth.hpp"
#include "ehs/config/controller_rows.hpp"
#include "ehs/model/describe_walk.hpp"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <toml++/toml.h>
#include <vector>

namespace ehs::config {
namespace {

using param::Info;

using param::PathVisitor;  // the key path of a walk (ehs/model/describe_walk.hpp)

std::string render(double x) { return param::format_number(x); }

// Every key (path, unit, rule, value) and every section path.
class Lister : public PathVisitor<Lister> {
 public:
  std::vector<KeyValue> keys;
  std::vector<std::string> sections;
  void number(const double& x, const Info& i, const param::Range& r) {
    add(i, r.text(), render(x), KeyValue::Kind::Number);
  }
  template <class Int>
  void integer(const Int& x, const Info& i, const param::Range& r) {
    add(i, r.text(true), std::to_string(static_cast<std::int64_t>(x)), KeyValue::Kind::Integer);
  }
  void flag(const bool& b, const Info& i) { add(i, "true or false", b ? "true" : "false", KeyValue::Kind::Boolean); }
  template <class E>
  void choice(const E& e, const Info& i, const param::Choices<E>& c) {
    const char* n = c.name_of(e);
    add(i, c.text(), n ? n : "?", KeyValue::Kind::Text);
  }
  void text(const std::string& s, const Info& i, param::TextRule r) {
    add(i, param::text_rule_text(r), s, KeyValue::Kind::Text);
  }
  void keyword(const std::string& s, const Info& i, const param::Names& n) { add(i, n.text(), s, KeyValue::Kind::Text); }
  void entered(const std::string& path) { sections.push_back(path); }

 private:
  void add(const Info& i, std::string rule, std::string value, KeyValue::Kind k) {
    keys.push_back({key_of(i), std::string(i.unit), std::move(rule), std::move(value), k});
  }
};

const Lister& default_keys() {
  static const Lister l = [] {
    Lister x;
    ControllerConfig c;
    param::describe(c, x);
    return x;
  }();
  return l;
}

bool is_key(const std::string& key) {
  const auto& k = default_keys().keys;
  return std::any_of(k.begin(), k.end(), [&](const KeyValue& r) { return r.key == key; });
}

std::vector<std::string> key_names() {
  std::vector<std::string> n;
  for (const auto& k : default_keys().keys) n.push_back(k.key);
  return n;
}

template <class Names>
std::string nearest(const std::string& s, const Names& names) {
  return param::nearest(s, names).name;
}

std::string shown(const toml::node& n) {
  std::ostringstream os;
  n.visit([&os](const auto& x) { os << x; });
  return os.str();
}

// Assigns every given leaf to its field (the conversions and messages of the scenario loader).
class Assigner : public PathVisitor<Assigner> {
 public:
  explicit Assigner(std::map<std::string, const toml::node*>& given) : given_(given) {}
  std::set<std::string> applied;

  void number(double& x, const Info& i, const param::Range& r) {
    const toml::node* g = take(i);
    if (!g) return;
    if (g->is_boolean() || !g->is_number()) {
      fail(*g, "must be a number in " + std::string(i.unit) + " (" + r.text() + ")");
    }
    x = *g->value<double>();
  }
  template <class Int>
  void integer(Int& x, const Info& i, const param::Range& r) {
    const toml::node* g = take(i);
    if (!g) return;
    const auto v = g->value_exact<std::int64_t>();
    if (!v) fail(*g, "must be an integer (" + r.text(true) + ")");
    if (*v < std::numeric_limits<Int>::min() || *v > std::numeric_limits<Int>::max() ||
        !r.ok(static_cast<double>(*v))) {
      fail(*g, "must be " + r.text(true) + " (got " + std::to_string(*v) + ")");
    }
    x = static_cast<Int>(*v);
  }
  void flag(bool& b, const Info& i) {
    const toml::node* g = take(i);
    if (!g) return;
    const auto v = g->value_exact<bool>();
    if (!v) fail(*g, "must be true or false");
    b = *v;
  }
  template <class E>
  void choice(E& e, const Info& i, const param::Choices<E>& c) {
    const toml::node* g = take(i);
    if (!g) return;
    const std::string s = text_of(*g, c.text());
    if (!c.parse(s, e)) fail(*g, "\"" + s + "\" is not allowed; " + c.text());
  }
  void text(std::string& s, const Info& i, param::TextRule r) {
    const toml::node* g = take(i);
    if (!g) return;
    s = text_of(*g, param::text_rule_text(r));
  }
  void keyword(std::string& s, const Info& i, const param::Names& n) {
    const toml::node* g = take(i);
    if (!g) return;
    s = text_of(*g, n.text());
    if (!n.contains(s)) {
      fail(*g, "\"" + s + "\" is not allowed; " + n.text() + " (did you mean \"" + nearest(s, n.items) + "\"?)");
    }
  }

 private:
  const toml::node* take(const Info& i) {
    key_ = key_of(i);
    return take_current();
  }
  const toml::node* take_current() {
    const auto it = given_.find(key_);
    if (it == given_.end()) return nullptr;
    applied.insert(key_);
    const toml::node* n = it->second;
    given_.erase(it);
    return n;
  }
  std::string text_of(const toml::node& g, const std::string& rule) {
    const auto s = g.value_exact<std::string>();
    if (!s) fail(g, "must be a string (" + rule + ")");
    return *s;
  }
  [[noreturn]] void fail(const toml::node& g, const std::string& what) {
    std::string got;
    if (what.find("(got ") == std::string::npos && what.find("is not allowed") == std::string::npos) {
      got = " (got " + shown(g) + ")";
    }
    throw ConfigError(key_ + ": " + what + got);
  }
  std::map<std::string, const toml::node*>& given_;
  std::string key_;
};

// The simulation's sections, and the own sections of the registry's controllers this library
// does not create (controller_rows.hpp).
bool is_simulation_section(std::string_view s) {
  const auto in = [s](const auto& names) { return std::find(names.begin(), names.end(), s) != names.end(); };
  return in(kSimulationSections) || in(kSimulationOnlySections);
}

void flatten(const toml::table& t, const std::string& prefix, std::map<std::string, const toml::node*>& out,
             bool json) {
  const auto& sections = default_keys().sections;
  for (const auto& [k, node] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (prefix.empty() && (is_simulation_section(key) || (json && key == "units"))) continue;
    if (const auto* sub = node.as_table()) {
      if (std::find(sections.begin(), sections.end(), key) == sections.end() && !is_key(key)) {
        std::vector<std::string> names(sections.begin(), sections.end());
        throw ConfigError("unknown section [" + key + "]; did you mean [" + nearest(key, names) +
                          "]? (`ehs keys` lists every key)");
      }
      if (is_key(key)) throw ConfigError(key + ": must be a single value, not a table");
      flatten(*sub, key, out, json);
    } else if (node.is_array()) {
      if (!is_key(key)) {
        throw ConfigError("unknown key '" + key + "'; did you mean '" + nearest(key, key_names()) +
                          "'? (`ehs keys` lists every key)");
      }
      throw ConfigError(key + " must be a single value, not an array");
    } else {
      if (!is_key(key)) {
        throw ConfigError("unknown key '" + key + "'; did you mean '" + nearest(key, key_names()) +
                          "'? (`ehs keys` lists every key)");
      }
      out.emplace(key, &node);
    }
  }
}

bool is_gain_key(const std::string& k) {
  return k == "observer.l1" || k == "observer.l2" || k == "observer.l3" || k == "observer.l4" ||
         k == "observer.epsilon";
}

ControllerConfig from_table(const toml::table& root, bool json) {
  std::map<std::string, const toml::node*> given;
  flatten(root, "", given, json);
  ControllerConfig c;
  Assigner a(given);
  param::describe(c, a);
  const bool gains = std::any_of(a.applied.begin(), a.applied.end(), is_gain_key);
  if (gains && a.applied.count("observer.bandwidth_rad_s") > 0) {
    throw ConfigError("observer.bandwidth_rad_s and observer.l1..l4/epsilon are two ways to set the same gains; give one");
  }
  c.observer.use_gains = gains;
  if (auto e = validate(c); !e.empty()) throw ConfigError(e);
  return c;
}

// JSON -> the same TOML tree (null is refused; integers stay integers).
// A configuration nests two levels (section.key); deeper input is refused before recursing.
constexpr int kMaxJsonDepth = 8;
std::unique_ptr<toml::node> to_toml(const nlohmann::json& j, const std::string& key, int depth = 0) {
  using nlohmann::json;
  if (depth > kMaxJsonDepth) throw ConfigError(key + ": nested too deeply (a configuration is section.key)");
  switch (j.type()) {
    case json::value_t::object: {
      auto t = std::make_unique<toml::table>();
      for (const auto& [k, v] : j.items()) {
        const std::string sub = key.empty() ? k : key + "." + k;
        auto n = to_toml(v, sub, depth + 1);
        if (n->is_table()) {
          t->insert(k, std::move(*n->as_table()));
        } else if (n->is_array()) {
          t->insert(k, std::move(*n->as_array()));
        } else {
          const std::string& name = k;  // a structured binding is not capturable before clang 16 (fuzz build)
          n->visit([&](auto& x) {
            using X = std::remove_cvref_t<decltype(x)>;
            if constexpr (!std::is_same_v<X, toml::table> && !std::is_same_v<X, toml::array>) t->insert(name, x);
          });
        }
      }
      return t;
    }
    case json::value_t::array: {
      auto a = std::make_unique<toml::array>();
      for (const auto& v : j) {
        if (v.is_number() || v.is_string() || v.is_boolean()) {
          if (v.is_boolean()) a->push_back(v.get<bool>());
          else if (v.is_string()) a->push_back(v.get<std::string>());
          else if (v.is_number_integer()) a->push_back(v.get<std::int64_t>());
          else a->push_back(v.get<double>());
        }
      }
      return a;
    }
    case json::value_t::string: {
      // JSON has no infinity or NaN: the strings "inf", "-inf", "nan" stand for them.
      const auto t = j.get<std::string>();
      if (t == "inf") return std::make_unique<toml::value<double>>(std::numeric_limits<double>::infinity());
      if (t == "-inf") return std::make_unique<toml::value<double>>(-std::numeric_limits<double>::infinity());
      if (t == "nan") return std::make_unique<toml::value<double>>(std::numeric_limits<double>::quiet_NaN());
      return std::make_unique<toml::value<std::string>>(t);
    }
    case json::value_t::boolean: return std::make_unique<toml::value<bool>>(j.get<bool>());
    case json::value_t::number_integer: return std::make_unique<toml::value<std::int64_t>>(j.get<std::int64_t>());
    case json::value_t::number_unsigned: {
      const auto u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(std::numeric_limits<std::int64_t>::max())) {
        return std::make_unique<toml::value<double>>(static_cast<double>(u));
      }
      return std::make_unique<toml::value<std::int64_t>>(static_cast<std::int64_t>(u));
    }
    case json::value_t::number_float: return std::make_unique<toml::value<double>>(j.get<double>());
    default: throw ConfigError(key + ": must be a number, a string or true/false (got " + j.dump() + ")");
  }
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
  toml::table root;
  try {
    root = toml::parse(text, std::string_view("config"));
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw ConfigError(std::to_string(b.line) + ":" + std::to_string(b.column) +
                      ": TOML syntax error: " + std::string(e.description()));
  }
  return from_table(root, false);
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
  const auto root = to_toml(j, "");
  return from_table(*root->as_table(), true);
}

std::vector<KeyValue> keys(const ControllerConfig& c) {
  Lister l;
  param::describe(c, l);
  std::vector<KeyValue> out;
  for (auto& k : l.keys) {
    if (c.observer.use_gains ? k.key == "observer.bandwidth_rad_s" : is_gain_key(k.key)) continue;
    out.push_back(std::move(k));
  }
  return out;
}

}  // namespace ehs::config

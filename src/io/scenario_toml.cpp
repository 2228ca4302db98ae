// Reading and writing scenario files: every consumer walks the schema's descriptions
// (schema.hpp); no key is spelled here.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>

#include "ehs/io/input_file.hpp"
#include "ehs/io/scenario.hpp"
#include "ehs/io/toml_limits.hpp"

namespace ehs::io {
namespace {

using param::Info;

enum class Kind { Number, Integer, Boolean, Choice, Text };

const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Number: return "number";
    case Kind::Integer: return "integer";
    case Kind::Boolean: return "boolean";
    case Kind::Choice: return "choice";
    case Kind::Text: return "text";
  }
  return "";
}

std::string quoted(const std::string& s) {
  std::ostringstream os;
  os << toml::value<std::string>(s);
  return os.str();
}

std::string render_double(double d) {
  if (std::isnan(d)) return "nan";
  if (std::isinf(d)) return d > 0 ? "inf" : "-inf";
  std::string s = param::format_number(d);  // shortest round trip
  if (s.find_first_of(".eEn") == std::string::npos) s += ".0";
  return s;
}

std::string section_of(const std::string& key) {
  const auto dot = key.rfind('.');
  return dot == std::string::npos ? std::string() : key.substr(0, dot);
}

// Every key of a scenario: kind, unit, rule text, doc and current value (TOML-rendered).
struct KeyRecord {
  std::string key;
  Kind kind;
  std::string unit, rule, doc, value;
  param::Range range{};
  std::vector<std::string> choices{};
  param::TextRule text_rule = param::TextRule::Any;
};

// The key path of a walk through the descriptions: a section adds "<name>.", inlined fields
// nothing. Self (CRTP) gets entered(path) for each section it enters.
template <class Self>
class PathVisitor {
 public:
  template <class Sub>
  void section(Sub& sub, const Info& i) {
    const std::string saved = prefix_;
    prefix_ += std::string(i.name);
    static_cast<Self&>(*this).entered(prefix_);
    prefix_ += ".";
    param::describe(sub, static_cast<Self&>(*this));
    prefix_ = saved;
  }
  template <class Sub>
  void inline_fields(Sub& sub) {
    param::describe(sub, static_cast<Self&>(*this));
  }
  void entered(const std::string&) {}

 protected:
  [[nodiscard]] std::string key_of(const Info& i) const { return prefix_ + std::string(i.name); }

 private:
  std::string prefix_;
};

class Lister : public PathVisitor<Lister> {
 public:
  std::vector<KeyRecord> keys;
  std::vector<std::string> sections;

  void number(const double& x, const Info& i, const param::Range& r) {
    add(i, Kind::Number, r.text(), render_double(x));
    keys.back().range = r;
  }
  template <class Int>
  void integer(const Int& x, const Info& i, const param::Range& r) {
    add(i, Kind::Integer, r.text(true), std::to_string(static_cast<std::int64_t>(x)));
    keys.back().range = r;
  }
  void flag(const bool& b, const Info& i) { add(i, Kind::Boolean, "true or false", b ? "true" : "false"); }
  template <class E>
  void choice(const E& e, const Info& i, const param::Choices<E>& c) {
    const char* n = c.name_of(e);
    add(i, Kind::Choice, c.text(), quoted(n ? n : "?"));
    for (const auto& [name, value] : c.items) keys.back().choices.emplace_back(name);
  }
  void text(const std::string& s, const Info& i, param::TextRule r) {
    add(i, Kind::Text, param::text_rule_text(r), quoted(s));
    keys.back().text_rule = r;
  }
  void keyword(const std::string& s, const Info& i, const param::Names& n) {
    add(i, Kind::Choice, n.text(), quoted(s));
    for (const auto name : n.items) keys.back().choices.emplace_back(name);
  }
  void entered(const std::string& path) { sections.push_back(path); }

 private:
  void add(const Info& i, Kind k, std::string rule, std::string value) {
    keys.push_back({key_of(i), k, std::string(i.unit), std::move(rule), std::string(i.doc),
                    std::move(value)});
  }
};

const Lister& default_keys() {
  static const Lister l = [] {
    Lister x;
    Scenario s;
    param::describe(s, x);
    return x;
  }();
  return l;
}

const KeyRecord* find_key(const std::string& key) {
  for (const auto& k : default_keys().keys) {
    if (k.key == key) return &k;
  }
  return nullptr;
}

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

bool is_gain_key(const std::string& k) {
  return k == "observer.l1" || k == "observer.l2" || k == "observer.l3" || k == "observer.l4" ||
         k == "observer.epsilon";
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

std::string to_toml(const Scenario& s) {
  Lister l;
  param::describe(s, l);
  // One [section] per section path, in the order the sections first appear.
  std::vector<std::string> order;
  std::map<std::string, std::string> body;
  for (const auto& k : l.keys) {
    if (s.observer.use_gains ? k.key == "observer.bandwidth_rad_s" : is_gain_key(k.key)) continue;
    const std::string sec = section_of(k.key);
    if (!body.count(sec)) order.push_back(sec);
    body[sec] += fmt::format("{} = {}\n", k.key.substr(sec.size() + 1), k.value);
  }
  std::string out = "# Fully resolved scenario written by ehs; `ehs run` of this file reproduces the run.\n";
  for (const auto& sec : order) out += "\n[" + sec + "]\n" + body[sec];
  return out;
}

std::vector<KeyInfo> scenario_keys() {
  std::vector<KeyInfo> keys;
  for (const auto& k : default_keys().keys) {
    KeyInfo i{k.key, k.unit, k.rule, k.doc, k.value, kind_name(k.kind)};
    i.lo = k.range.lo;
    i.hi = k.range.hi;
    i.lo_closed = k.range.lo_closed;
    i.hi_closed = k.range.hi_closed;
    i.allow_inf = k.range.allow_inf;
    i.choices = k.choices;
    i.text_rule = k.text_rule == param::TextRule::FileName ? "file_name"
                  : k.text_rule == param::TextRule::List   ? "list"
                                                           : "any";
    keys.push_back(std::move(i));
  }
  return keys;
}

std::string keys_markdown() {
  std::string md =
      "# Scenario keys\n\nGenerated by `ehs keys` from the field descriptions beside each parameter struct (the same\n"
      "descriptions drive the loader, `--set`, the resolved-scenario writer and validation). A key is the path of\n"
      "section and field names. SI units, valve current in mA. Unknown keys and sections are errors.\n"
      "`observer.bandwidth_rad_s` and `observer.l1..l4, epsilon` are two ways to give the observer: a file names one.\n\n"
      "| key | unit | default | rule | meaning |\n|---|---|---|---|---|\n";
  for (const auto& k : scenario_keys()) {
    md += fmt::format("| `{}` | {} | `{}` | {} | {} |\n", k.key, k.unit, k.default_value, k.rule, k.meaning);
  }
  md += "\n## Controllers (`controller.type`)\n\n| name | parameters from | what |\n|---|---|---|\n";
  for (const auto& c : controllers()) md += fmt::format("| `{}` | {} | {} |\n", c.name, c.sections, c.doc);
  return md;
}

std::string keys_json() {
  toml::array arr;
  for (const auto& k : scenario_keys()) {
    toml::table t{{"key", k.key},         {"unit", k.unit},   {"rule", k.rule},           {"meaning", k.meaning},
                  {"default", k.default_value}, {"kind", k.kind}, {"lo_closed", k.lo_closed}, {"hi_closed", k.hi_closed},
                  {"allow_inf", k.allow_inf}, {"text_rule", k.text_rule}};
    // JSON has no infinity: an absent bound is left out.
    if (std::isfinite(k.lo)) t.insert("lo", k.lo);
    if (std::isfinite(k.hi)) t.insert("hi", k.hi);
    toml::array choices;
    for (const auto& c : k.choices) choices.push_back(c);
    t.insert("choices", std::move(choices));
    arr.push_back(std::move(t));
  }
  std::ostringstream os;
  os << toml::json_formatter{arr};
  return os.str() + "\n";
}

}  // namespace ehs::io

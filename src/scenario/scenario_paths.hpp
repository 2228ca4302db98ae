// SPDX-License-Identifier: BSD-3-Clause
// Internal to ehs::scenario: the walk of the scenario's descriptions by key path (PathVisitor), the
// list of every key with its kind, rule and value (Lister), and the key lookup; shared by the
// reader (scenario_toml.cpp), the writer and key reference (scenario_keys.cpp) and the messages
// for unknown keys (scenario_names.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ehs/scenario/scenario.hpp"
#include "ehs/model/describe_walk.hpp"

namespace ehs::scenario::detail {

using param::Info;

enum class Kind { Number, Integer, Boolean, Choice, Text };

inline const char* kind_name(Kind k) {
  switch (k) {
    case Kind::Number: return "number";
    case Kind::Integer: return "integer";
    case Kind::Boolean: return "boolean";
    case Kind::Choice: return "choice";
    case Kind::Text: return "text";
  }
  return "";
}

/// A string as a TOML string literal.
[[nodiscard]] std::string quoted(const std::string& s);
/// A double as TOML (shortest round trip; "1.0" rather than "1").
[[nodiscard]] std::string render_double(double d);

// Every key of a scenario: kind, unit, rule text, doc and current value (TOML-rendered).
struct KeyRecord {
  std::string key;
  Kind kind;
  std::string unit, rule, doc, value;
  param::Range range{};
  std::vector<std::string> choices{};
  param::TextRule text_rule = param::TextRule::Any;
};

using param::PathVisitor;  // the key path of a walk (ehs/model/describe_walk.hpp)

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

/// Every key of a default scenario (and its sections), described once.
[[nodiscard]] const Lister& default_keys();
/// The key record of `key`, or nullptr.
[[nodiscard]] const KeyRecord* find_key(const std::string& key);
/// Throws the message for an unknown key: a renamed key gives its new name, others the nearest key.
[[noreturn]] void unknown_key(const std::string& origin, const std::string& key);
/// observer.l1..l4, observer.epsilon: the keys of the observer given by its gains.
[[nodiscard]] bool is_gain_key(const std::string& k);

}  // namespace ehs::scenario::detail

// SPDX-License-Identifier: BSD-3-Clause
// The one reader of described keys, for both doors: the configuration library (parse_toml,
// parse_json) and the scenario loader (a scenario file, --set). Values given by key path are
// assigned to the fields of a description (describe(), beside each struct), converted to the
// field's type or refused with a message naming the key, the rule and the value:
//   "[WHERE: ]KEY: must be RULE (got VALUE)"
// WHERE is the file name or "--set" for the scenario loader and nothing for the library. What
// the two doors differ in is a parameter: the sections they skip, the names they know (and the
// scenario's renamed keys), the prefix. The TOML side (a text into given values, their shown
// text) is compiled in ehs_config (key_reader.cpp); this header needs the standard library only.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "ehs/config/controller_config.hpp"
#include "ehs/model/describe_walk.hpp"

namespace ehs::config {

/// One value given for a key: as read, how it was written and where it came from.
struct GivenValue {
  /// monostate: a value of no setting's type (a TOML date or time).
  using Value = std::variant<std::monostate, double, std::int64_t, bool, std::string>;
  Value value;
  std::string shown;  ///< as TOML writes it, for "(got ...)"
  std::string where;  ///< the message prefix: a file name, "--set"; empty: none
};
using GivenValues = std::map<std::string, GivenValue>;

/// `what`, prefixed "WHERE: " unless where is empty.
[[nodiscard]] inline std::string located(const std::string& where, const std::string& what) {
  return where.empty() ? what : where + ": " + what;
}

/// Assigns each given value to the described field of its key (and removes it from `given`).
class ValueAssigner : public param::PathVisitor<ValueAssigner> {
 public:
  ValueAssigner(GivenValues& given, std::set<std::string>& applied) : given_(given), applied_(applied) {}

  void number(double& x, const param::Info& i, const param::Range& r) {
    const GivenValue* g = take(i);
    if (!g) return;
    // An integer is a number where a double holds it exactly (|n| <= 2^53).
    constexpr auto kWhole = std::int64_t{1} << std::numeric_limits<double>::digits;
    if (const auto* d = std::get_if<double>(&g->value)) {
      x = *d;
    } else if (const auto* n = std::get_if<std::int64_t>(&g->value); n && *n >= -kWhole && *n <= kWhole) {
      x = static_cast<double>(*n);
    } else {
      fail(*g, "must be a number in " + std::string(i.unit) + " (" + r.text() + ")");
    }
  }
  template <class Int>
  void integer(Int& x, const param::Info& i, const param::Range& r) {
    const GivenValue* g = take(i);
    if (!g) return;
    const auto* v = std::get_if<std::int64_t>(&g->value);
    if (!v) fail(*g, "must be an integer (" + r.text(true) + ")");
    if (*v < std::numeric_limits<Int>::min() || *v > std::numeric_limits<Int>::max() ||
        !r.ok(static_cast<double>(*v))) {
      fail(*g, "must be " + r.text(true) + " (got " + std::to_string(*v) + ")");
    }
    x = static_cast<Int>(*v);
  }
  void flag(bool& b, const param::Info& i) {
    const GivenValue* g = take(i);
    if (!g) return;
    const auto* v = std::get_if<bool>(&g->value);
    if (!v) fail(*g, "must be true or false");
    b = *v;
  }
  template <class E>
  void choice(E& e, const param::Info& i, const param::Choices<E>& c) {
    const GivenValue* g = take(i);
    if (!g) return;
    const std::string s = text_of(*g, c.text());
    if (!c.parse(s, e)) fail(*g, "\"" + s + "\" is not allowed; " + c.text());
  }
  void text(std::string& s, const param::Info& i, param::TextRule r) {
    const GivenValue* g = take(i);
    if (!g) return;
    s = text_of(*g, param::text_rule_text(r));
  }
  void keyword(std::string& s, const param::Info& i, const param::Names& n) {
    const GivenValue* g = take(i);
    if (!g) return;
    s = text_of(*g, n.text());
    if (!n.contains(s)) fail(*g, param::not_allowed(s, n));
  }

 private:
  const GivenValue* take(const param::Info& i) {
    key_ = key_of(i);
    const auto it = given_.find(key_);
    if (it == given_.end()) return nullptr;
    applied_.insert(key_);
    current_ = std::move(it->second);
    given_.erase(it);
    return &current_;
  }
  std::string text_of(const GivenValue& g, const std::string& rule) {
    const auto* s = std::get_if<std::string>(&g.value);
    if (!s) fail(g, "must be a string (" + rule + ")");
    return *s;
  }
  [[noreturn]] void fail(const GivenValue& g, const std::string& what) {
    // The offending value, as written (unless the message already shows it).
    std::string got;
    if (what.find("(got ") == std::string::npos && what.find("is not allowed") == std::string::npos) {
      got = " (got " + g.shown + ")";
    }
    throw ConfigError(located(g.where, key_ + ": " + what + got));
  }
  GivenValues& given_;
  std::set<std::string>& applied_;
  std::string key_;
  GivenValue current_;
};

/// Assigns the given values to obj's described fields; the keys assigned are returned and
/// removed from `given` (what is left has no field). Throws ConfigError.
template <class T>
std::set<std::string> assign_values(T& obj, GivenValues& given) {
  std::set<std::string> applied;
  ValueAssigner a(given, applied);
  param::describe(obj, a);
  return applied;
}

/// The observer is designed from its bandwidth or given by its gains: whichever `applied` names
/// (an input read later, --set after the file, decides again); naming both in one input is an
/// error (ConfigError, prefixed by where).
void decide_observer_design(ObserverSection& observer, const std::set<std::string>& applied, const std::string& where);

/// The leaves of a document: every value by key path, and the paths of its tables and arrays, in
/// document order (tables before what they hold).
struct Leaves {
  GivenValues values;
  std::vector<std::string> tables, arrays;
};

/// A TOML syntax error: where in the text, and the parser's description.
class TomlSyntaxError : public std::runtime_error {
 public:
  TomlSyntaxError(std::size_t line, std::size_t column, const std::string& description)
      : std::runtime_error(description), line(line), column(column) {}
  std::size_t line, column;
};

/// The top-level names a reader leaves out, with all they hold.
using SkipSection = std::function<bool(std::string_view)>;

/// Parses a TOML text (named `source` for the parser) into its leaves, each given value located
/// at `where`. Throws TomlSyntaxError. The caller bounds the text first (toml_depth.hpp).
[[nodiscard]] Leaves read_toml(std::string_view text, std::string_view source, const SkipSection& skip,
                               const std::string& where);
/// A value as given (a --set): its shown text as TOML writes it.
[[nodiscard]] GivenValue given_value(GivenValue::Value v, std::string where);

/// What a description knows (its KeyLister), and the keys renamed since (old, new).
struct KnownNames {
  const param::KeyLister& described;
  std::span<const std::pair<const char*, const char*>> renamed{};
  std::string_view listed_in = "`ehs keys` lists every key";  ///< where the keys are listed, for the messages
  [[nodiscard]] const param::KeyEntry* find(const std::string& key) const;  ///< nullptr if unknown
  [[nodiscard]] bool is_key(const std::string& key) const;
  [[nodiscard]] bool is_section(const std::string& path) const;
  /// Throws ConfigError: "[WHERE: ]key 'OLD' was renamed to 'NEW'", or "[WHERE: ]unknown key
  /// 'KEY'; did you mean 'NEAREST'? (LISTED_IN)".
  [[noreturn]] void unknown_key(const std::string& where, const std::string& key) const;
};

/// Checks the names of the leaves against what the description knows: the arrays (no key takes
/// one), then the tables (an unknown section gives the nearest one; a key written as a table is
/// refused), then the values. Throws ConfigError, prefixed by where.
void check_names(const Leaves& leaves, const KnownNames& known, const std::string& where);

}  // namespace ehs::config

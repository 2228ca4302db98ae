// SPDX-License-Identifier: BSD-3-Clause
// Walks over the descriptions (describe.hpp) that every text front end needs: the key path of a
// field (PathVisitor), the one lister of every key (KeyLister) and the nearest known name for a
// misspelt one ("did you mean"). Shared by
// the scenario loader (ehs::scenario) and the configuration library (ehs::config). Standard library only.
#pragma once

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "ehs/model/describe.hpp"

namespace ehs::param {

/// The key path of a walk through the descriptions: a section adds "<name>.", inlined fields
/// nothing. Self (CRTP) gets entered(path) for each section it enters and builds keys with key_of().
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

/// What a described setting is, for the text front ends.
enum class KeyKind { Number, Integer, Boolean, Choice, Text };

/// One key of a description: its path, kind, unit, rule (as text and as data), meaning and value.
struct KeyEntry {
  std::string key;
  KeyKind kind = KeyKind::Number;
  std::string unit, rule, doc;
  Range range{};                       ///< numbers and integers
  std::vector<std::string> choices{};  ///< choices and keywords: the allowed names
  TextRule text_rule = TextRule::Any;  ///< text
  double number = 0.0;                 ///< the value of a number
  std::int64_t integer = 0;            ///< of an integer
  bool flag = false;                   ///< of a flag
  std::string text{};                  ///< of a choice (its name, "?" if it has none), keyword or text
};

/// Every key of a description (and every section path), in description order: the one lister
/// of both doors (the scenario's key reference and writer, the configuration library's keys()).
/// It only reads: it walks a const object.
class KeyLister : public PathVisitor<KeyLister> {
 public:
  std::vector<KeyEntry> keys;
  std::vector<std::string> sections;

  void number(const double& x, const Info& i, const Range& r) {
    add(i, KeyKind::Number, r.text()).number = x;
    keys.back().range = r;
  }
  template <class Int>
  void integer(const Int& x, const Info& i, const Range& r) {
    add(i, KeyKind::Integer, r.text(true)).integer = static_cast<std::int64_t>(x);
    keys.back().range = r;
  }
  void flag(const bool& b, const Info& i) { add(i, KeyKind::Boolean, "true or false").flag = b; }
  template <class E>
  void choice(const E& e, const Info& i, const Choices<E>& c) {
    const char* n = c.name_of(e);
    add(i, KeyKind::Choice, c.text()).text = n ? n : "?";
    for (const auto& [name, value] : c.items) keys.back().choices.emplace_back(name);
  }
  void text(const std::string& s, const Info& i, TextRule r) {
    add(i, KeyKind::Text, text_rule_text(r)).text = s;
    keys.back().text_rule = r;
  }
  void keyword(const std::string& s, const Info& i, const Names& n) {
    add(i, KeyKind::Choice, n.text()).text = s;
    for (const auto name : n.items) keys.back().choices.emplace_back(name);
  }
  void entered(const std::string& path) { sections.push_back(path); }

 private:
  KeyEntry& add(const Info& i, KeyKind k, std::string rule) {
    KeyEntry e;
    e.key = key_of(i);
    e.kind = k;
    e.unit = std::string(i.unit);
    e.rule = std::move(rule);
    e.doc = std::string(i.doc);
    keys.push_back(std::move(e));
    return keys.back();
  }
};

/// The keys of the observer given by its gains (observer.l1..l4, observer.epsilon): a
/// description lists them or observer.bandwidth_rad_s, whichever designs the observer.
[[nodiscard]] inline bool is_observer_gain_key(std::string_view k) {
  return k == "observer.l1" || k == "observer.l2" || k == "observer.l3" || k == "observer.l4" ||
         k == "observer.epsilon";
}

/// Validates each section of a walk: its validate(prefix) where it has one (field rules and its
/// own cross-field rules), else only the field rules; the prefix is the section's key. The first
/// problem is kept in `error`.
class SectionValidator {
 public:
  std::string error;
  template <class Sub>
  void section(Sub& sub, const Info& i) {
    if (!error.empty()) return;
    const std::string prefix = std::string(i.name) + ".";
    if constexpr (requires { sub.validate(std::string_view{}); }) {
      error = sub.validate(prefix);
    } else {
      error = param::check(sub, prefix);
    }
  }
};

/// Levenshtein distance, case-insensitive.
[[nodiscard]] inline std::size_t edit_distance(const std::string& a, const std::string& b) {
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

/// The name of `names` nearest to `s` (the first of equals) and its distance.
struct Nearest {
  std::string name;
  std::size_t distance = ~std::size_t{0};
};
template <class Names>
[[nodiscard]] Nearest nearest(const std::string& s, const Names& names) {
  Nearest best;
  for (const auto& n : names) {
    const std::string t(n);
    if (const std::size_t d = edit_distance(s, t); d < best.distance) best = {t, d};
  }
  return best;
}

/// The refusal of a name that `names` does not hold:
/// "\"S\" is not allowed; one of: A, B (did you mean \"A\"?)".
[[nodiscard]] inline std::string not_allowed(const std::string& s, const Names& names) {
  return "\"" + s + "\" is not allowed; " + names.text() + " (did you mean \"" + nearest(s, names.items).name + "\"?)";
}

}  // namespace ehs::param

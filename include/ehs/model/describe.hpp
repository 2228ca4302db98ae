// SPDX-License-Identifier: BSD-3-Clause
// Describing a parameter struct once, beside the struct, in the spirit of Drake's Serialize():
//
//   struct FrictionParams {
//     double fc_N = 51.3;
//     template <class Self, class V> static void describe(Self& self, V& v) {
//       v.number(self.fc_N, {"fc", "N", "Coulomb friction f_c of (33)"}, param::non_negative());
//     }
//   };
//
// One list of fields (name, unit, one-line doc, rule; the default is the value of a
// default-constructed struct) drives every consumer: validate() (param::check below), the TOML
// loader and writer, `--set`, `ehs keys` and docs/scenario-keys.md, and the bindings. A scenario
// key is the path of nested names (section names joined by '.'), so a refusal names the key
// without any rewriting of messages.
//
// Self is the struct or a const one (param::describe(obj, v) calls it): a visitor that only reads
// takes const references (number(const double&, ...)) and walks a const object.
// A visitor V provides (every call is optional for a struct; a visitor implements those it meets):
//   v.number(double&, Info, Range)              real setting with its rule
//   v.integer(Int&, Info, Range)                 integer setting (int, std::int64_t)
//   v.flag(bool&, Info)                          true / false
//   v.choice(Enum&, Info, const Choices<Enum>&)  one of a fixed set of names
//   v.text(std::string&, Info, TextRule)         free text (io-level structs only)
//   v.keyword(std::string&, Info, Names)         one of a list of names kept elsewhere
//   v.section(Sub&, Info)                        nested struct: keys "<name>.<field>"
//   v.inline_fields(Sub&)                        a sub-struct whose fields sit at this level
// Standard library only: the real-time core uses it.
#pragma once

#include <charconv>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace ehs::param {

/// What a field is called and what it means. `name` is its key component (the paper's symbol
/// where it has one); `unit` is "-" for dimensionless settings.
struct Info {
  std::string_view name;
  std::string_view unit;
  std::string_view doc;
};

/// Shortest text that reads back to the same double ("inf", "-inf", "nan" for the others).
[[nodiscard]] inline std::string format_number(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, x);
  return std::string(buf, r.ptr);
}

/// The rule of a numeric setting: lo <(=) x <(=) hi, finite unless +inf is allowed.
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_closed = true;
  bool hi_closed = true;
  bool allow_inf = false;   ///< +inf accepted (e.g. "no bound")
  const char* note = "";    ///< appended to the rule text, e.g. "0 = ideal"
  bool allow_nan = false;   ///< NaN accepted (e.g. "not given"; the note says what it means)

  [[nodiscard]] constexpr bool ok(double x) const noexcept {
    if (std::isnan(x)) return allow_nan;
    if (std::isinf(x)) return allow_inf && x > 0;  // +inf beside a finite range: "in (0, 1] (inf = ...)"
    const bool above = lo_closed ? x >= lo : x > lo;
    const bool below = hi_closed ? x <= hi : x < hi;
    return above && below;
  }
  /// "finite and > 0", "in (0, 1]", ">= 0 (inf = no bound)", "in 0..31 (0 = ideal)", ...
  [[nodiscard]] std::string text(bool integer = false) const {
    const bool has_lo = std::isfinite(lo), has_hi = std::isfinite(hi);
    std::string t;
    if (integer && has_lo && has_hi) {
      t = "in " + std::to_string(static_cast<long long>(lo)) + ".." + std::to_string(static_cast<long long>(hi));
    } else if (has_lo && has_hi) {
      t = std::string("in ") + (lo_closed ? "[" : "(") + format_number(lo) + ", " + format_number(hi) +
          (hi_closed ? "]" : ")");
    } else if (has_lo) {
      t = std::string(integer || allow_inf ? "" : "finite and ") + (lo_closed ? ">= " : "> ") + format_number(lo);
    } else if (has_hi) {
      t = std::string(integer ? "" : "finite and ") + (hi_closed ? "<= " : "< ") + format_number(hi);
    } else {
      t = integer ? "any integer" : "finite";
    }
    if (allow_inf) t += " (inf = no bound)";
    if (note[0] != '\0') t += std::string(" (") + note + ")";
    return t;
  }
};

[[nodiscard]] constexpr Range finite(const char* note = "") noexcept {
  Range r;
  r.note = note;
  return r;
}
[[nodiscard]] constexpr Range positive(const char* note = "") noexcept {
  return {0.0, std::numeric_limits<double>::infinity(), false, true, false, note};
}
[[nodiscard]] constexpr Range non_negative(const char* note = "") noexcept {
  return {0.0, std::numeric_limits<double>::infinity(), true, true, false, note};
}
[[nodiscard]] constexpr Range greater_than(double lo, const char* note = "") noexcept {
  return {lo, std::numeric_limits<double>::infinity(), false, true, false, note};
}
[[nodiscard]] constexpr Range at_least(double lo, const char* note = "") noexcept {
  return {lo, std::numeric_limits<double>::infinity(), true, true, false, note};
}
[[nodiscard]] constexpr Range closed(double lo, double hi, const char* note = "") noexcept {
  return {lo, hi, true, true, false, note};
}
[[nodiscard]] constexpr Range half_open(double lo, double hi, const char* note = "") noexcept {
  return {lo, hi, false, true, false, note};  // (lo, hi]
}
[[nodiscard]] constexpr Range open(double lo, double hi, const char* note = "") noexcept {
  return {lo, hi, false, false, false, note};
}
/// Finite, or NaN for "not given" (the note says what NaN means, e.g. "NaN = not measured").
[[nodiscard]] constexpr Range finite_or_nan(const char* note) noexcept {
  Range r;
  r.note = note;
  r.allow_nan = true;
  return r;
}
/// >= 0, or +inf for "unbounded".
[[nodiscard]] constexpr Range non_negative_or_inf(const char* note = "") noexcept {
  return {0.0, std::numeric_limits<double>::infinity(), true, true, true, note};
}

/// The names of an enum's values, in order; the first is not special.
template <class E>
struct Choices {
  std::initializer_list<std::pair<const char*, E>> items;
  [[nodiscard]] const char* name_of(E e) const noexcept {
    for (const auto& [n, v] : items) {
      if (v == e) return n;
    }
    return nullptr;
  }
  [[nodiscard]] bool parse(std::string_view name, E& out) const noexcept {
    for (const auto& [n, v] : items) {
      if (name == n) {
        out = v;
        return true;
      }
    }
    return false;
  }
  [[nodiscard]] std::string text() const {
    std::string t = "one of: ";
    bool first = true;
    for (const auto& [n, v] : items) {
      t += (first ? "" : ", ") + std::string(n);
      first = false;
    }
    return t;
  }
};

/// The allowed values of a text setting whose values come from a list kept elsewhere (e.g. the
/// registry of controllers).
struct Names {
  std::span<const std::string_view> items;
  [[nodiscard]] bool contains(std::string_view s) const noexcept {
    for (const auto n : items) {
      if (n == s) return true;
    }
    return false;
  }
  [[nodiscard]] std::string text() const {
    std::string t = "one of: ";
    for (std::size_t i = 0; i < items.size(); ++i) t += (i ? ", " : "") + std::string(items[i]);
    return t;
  }
};

/// Rules of a text setting.
enum class TextRule {
  Any,       ///< any text
  FileName,  ///< a plain file name: non-empty, no '/', '\\', whitespace or control characters, not "." or ".."
  List,      ///< comma-separated names (checked by the consumer)
};
[[nodiscard]] inline const char* text_rule_text(TextRule r) noexcept {
  switch (r) {
    case TextRule::Any: return "any text";
    case TextRule::FileName: return "a plain file name (letters, digits, '-', '_', '.'; not '.' or '..')";
    case TextRule::List: return "comma-separated names";
  }
  return "";
}
[[nodiscard]] inline bool text_ok(TextRule r, std::string_view s) noexcept {
  if (r != TextRule::FileName) return true;
  if (s.empty() || s == "." || s == ".." || s.size() > 100) return false;
  for (const char c : s) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' ||
                       c == '_' || c == '.';
    if (!plain) return false;
  }
  return true;
}

/// Describes obj to v: T::describe(obj, v). A describe() is a static template over the object's
/// constness (`template <class Self, class V> static void describe(Self& self, V& v)`), so a
/// visitor that only reads walks a const object and gets const references, and one that writes
/// needs a non-const object. (A struct with a plain member `describe(V&)` is described too,
/// non-const only.)
template <class T, class V>
void describe(T& obj, V& v) {
  using Plain = std::remove_const_t<T>;
  if constexpr (requires { Plain::describe(obj, v); }) {
    Plain::describe(obj, v);
  } else {
    obj.describe(v);
  }
}

/// Joins a key prefix ("" or "plant.") and a name.
[[nodiscard]] inline std::string join(std::string_view prefix, std::string_view name) {
  std::string k(prefix);
  k += name;
  return k;
}

/// The first field whose value breaks its rule, as "KEY: must be RULE (got VALUE)"; empty if
/// every field is valid. KEY is `prefix` + the path of names. This is the field part of every
/// describe()d struct's validate(); cross-field rules follow it there.
class Checker {
 public:
  explicit Checker(std::string prefix = {}) : prefix_(std::move(prefix)) {}

  void number(const double& x, const Info& i, const Range& r) {
    if (error.empty() && !r.ok(x)) fail(i, "must be " + r.text(), format_number(x));
  }
  template <class Int>
  void integer(const Int& x, const Info& i, const Range& r) {
    if (error.empty() && !r.ok(static_cast<double>(x))) {
      fail(i, "must be " + r.text(true), std::to_string(static_cast<std::int64_t>(x)));
    }
  }
  void flag(const bool&, const Info&) {}
  template <class E>
  void choice(const E& e, const Info& i, const Choices<E>& c) {
    if (error.empty() && c.name_of(e) == nullptr) {
      fail(i, "must be " + c.text(), std::to_string(static_cast<long long>(e)));
    }
  }
  void text(const std::string& s, const Info& i, TextRule r) {
    if (error.empty() && !text_ok(r, s)) fail(i, std::string("must be ") + text_rule_text(r), "\"" + s + "\"");
  }
  void keyword(const std::string& s, const Info& i, const Names& n) {
    if (error.empty() && !n.contains(s)) fail(i, "must be " + n.text(), "\"" + s + "\"");
  }
  template <class Sub>
  void section(Sub& sub, const Info& i) {
    if (!error.empty()) return;
    Checker inner(join(prefix_, i.name) + ".");
    describe(sub, inner);
    error = std::move(inner.error);
  }
  template <class Sub>
  void inline_fields(Sub& sub) {
    if (error.empty()) describe(sub, *this);
  }

  std::string error;

 private:
  void fail(const Info& i, const std::string& rule, const std::string& value) {
    error = join(prefix_, i.name) + ": " + rule + " (got " + value + ")";
  }
  std::string prefix_;
};

/// The field rules of a describe()d struct: empty if valid, else the first problem naming
/// prefix + the field's key, the rule and the value.
template <class T>
[[nodiscard]] std::string check(const T& obj, std::string_view prefix = {}) {
  Checker c{std::string(prefix)};
  describe(obj, c);
  return std::move(c.error);
}

}  // namespace ehs::param

namespace ehs::param {

/// Calls f(info, x) for every real (double) field at the top level of obj and of its inlined
/// fields, in description order (sections are not entered). For per-parameter operations such
/// as the uncertainty of every plant parameter.
/// (f gets a const double& for a const obj.)
template <class F>
class NumberWalker {
 public:
  explicit NumberWalker(F& f) : f_(f) {}
  template <class D>
  void number(D& x, const Info& i, const Range&) {
    f_(i, x);
  }
  template <class Int>
  void integer(const Int&, const Info&, const Range&) {}
  void flag(const bool&, const Info&) {}
  template <class E>
  void choice(const E&, const Info&, const Choices<E>&) {}
  void text(const std::string&, const Info&, TextRule) {}
  void keyword(const std::string&, const Info&, const Names&) {}
  template <class Sub>
  void section(Sub&, const Info&) {}
  template <class Sub>
  void inline_fields(Sub& sub) { describe(sub, *this); }

 private:
  F& f_;
};
template <class T, class F>
void for_each_number(T& obj, F f) {
  NumberWalker<F> w(f);
  describe(obj, w);
}

}  // namespace ehs::param

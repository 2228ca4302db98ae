// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/scenario/toml_limits.hpp"

#include <fmt/format.h>

#include <toml++/toml.h>

#include "ehs/config/toml_depth.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::scenario {
namespace {


// The offset of the first byte that is not part of well-formed UTF-8 (no overlong forms, no
// surrogates, at most U+10FFFF), or npos.
std::size_t invalid_utf8_at(std::string_view s) noexcept {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    unsigned lo = 0x80, hi = 0xBF;  // the allowed range of the second byte
    if (c < 0x80) {
      ++i;
      continue;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 2;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 3;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    for (std::size_t k = 1; k <= n; ++k) {
      if (i + k >= s.size()) return i;
      const auto d = static_cast<unsigned char>(s[i + k]);
      if (d < (k == 1 ? lo : 0x80u) || d > (k == 1 ? hi : 0xBFu)) return i;
    }
    i += n + 1;
  }
  return std::string_view::npos;
}

}  // namespace

int toml_nesting_depth(std::string_view text, int stop_at) { return config::toml_nesting_depth(text, stop_at).depth; }

std::string check_toml_limits(std::string_view text, const std::string& origin, std::size_t max_bytes, int max_depth) {
  if (text.size() > max_bytes) {
    return fmt::format("{}: the text is {} bytes, more than the limit of {} bytes of a scenario", origin, text.size(),
                       max_bytes);
  }
  const config::TomlDepth s = config::toml_nesting_depth(text, max_depth + 1);
  if (s.depth > max_depth) {
    return fmt::format(
        "{}:{}: nesting deeper than {} levels (table headers, dotted keys, arrays and inline tables; scenario keys "
        "have at most 3), refused before parsing",
        origin, s.line, max_depth);
  }
  return {};
}

OverrideValue parse_override_value(const std::string& key, const std::string& value) {
  const std::string where = "--set " + key;
  if (value.size() > kMaxOverrideValueBytes) {
    throw ScenarioError(fmt::format("{}: the value is {} bytes, more than the limit of {} bytes", where, value.size(),
                                    kMaxOverrideValueBytes));
  }
  if (value.find_first_of("\n\r") != std::string::npos) {
    throw ScenarioError(where +
                        ": the value must be one line: one TOML value (a number, true/false or a string), "
                        "not a newline that starts more TOML");
  }
  if (const std::size_t at = invalid_utf8_at(value); at != std::string_view::npos) {
    throw ScenarioError(fmt::format("{}: the value is not valid UTF-8 (byte 0x{:02X} at offset {})", where,
                                    static_cast<unsigned char>(value[at]), at));
  }
  const std::string doc = "v = " + value;
  if (toml_nesting_depth(doc) > kMaxTomlDepth) {
    throw ScenarioError(fmt::format("{}: the value nests deeper than {} levels", where, kMaxTomlDepth));
  }
  OverrideValue out;
  out.value = value;
  toml::table t;
  try {
    t = toml::parse(doc, std::string_view{"--set"});
  } catch (const toml::parse_error&) {
    return out;  // not TOML: a string for text keys
  }
  const toml::node* n = t.get("v");
  if (t.size() != 1 || n == nullptr) return out;  // one line of "v = ..." defines only v
  if (n->is_array() || n->is_table()) {
    throw ScenarioError(where + ": the value must be one value (a number, true/false or a string), not an " +
                        (n->is_array() ? "array" : "inline table"));
  }
  if (const auto i = n->value_exact<std::int64_t>()) {
    out.kind = OverrideValue::Kind::Integer;
    out.value = *i;
  } else if (const auto d = n->value_exact<double>()) {
    out.kind = OverrideValue::Kind::Real;
    out.value = *d;
  } else if (const auto b = n->value_exact<bool>()) {
    out.kind = OverrideValue::Kind::Boolean;
    out.value = *b;
  } else if (const auto s = n->value_exact<std::string>()) {
    out.kind = OverrideValue::Kind::String;
    out.value = *s;
  }
  return out;  // a date or time stays Raw: its text
}

}  // namespace ehs::scenario

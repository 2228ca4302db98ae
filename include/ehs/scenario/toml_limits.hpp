// SPDX-License-Identifier: BSD-3-Clause
// Input limits checked before a TOML parser sees the text, and the parser of one `--set` value.
//
// toml++ builds nested tables recursively: a header such as [a.a.a. ... .a] with tens of
// thousands of components (about 100 KB of text) overflows the stack inside the parser. A
// scenario needs three levels (sensors.position.adc_bits), so the text is scanned first, without
// recursion, and refused when it is larger than kMaxTomlBytes or nests deeper than
// kMaxTomlDepth; the message names the line and the rule.
//
// Depth counts every level a key opens: the components of a [table] or [[array]] header, the
// components of a dotted key added to those of the table it is in, and each array or inline
// table a value opens (with the keys inside an inline table); after the first [[array]] header
// each key component counts two (it may step through an array of tables and its last table).
// The scanner knows TOML's strings
// (basic, literal, multi-line), comments and quoted keys, so a '.' or '[' inside them is not a
// level. On text it cannot read it moves to the next line; the TOML parser then reports the
// syntax error.
//
// A `--set KEY=VALUE` value is exactly one TOML value on one line: a number, true/false, a
// quoted string or a date; text that is not TOML is a string for text keys. A newline in it
// (which would let the value open a table: `1\n[a]\nb = 2`) is refused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <variant>

namespace ehs::scenario {

/// Largest scenario text (bytes) the loader parses.
inline constexpr std::size_t kMaxTomlBytes = 1024 * 1024;
/// Deepest nesting (see above) the loader parses; the schema uses 3.
inline constexpr int kMaxTomlDepth = 16;
/// Longest `--set` value (bytes).
inline constexpr std::size_t kMaxOverrideValueBytes = 4096;

/// Empty if `text` is within the limits; else "ORIGIN:LINE: ..." naming the rule and the value.
[[nodiscard]] std::string check_toml_limits(std::string_view text, const std::string& origin,
                                            std::size_t max_bytes = kMaxTomlBytes, int max_depth = kMaxTomlDepth);

/// The deepest nesting of `text` as defined above, counted up to `stop_at` (the scan ends there).
[[nodiscard]] int toml_nesting_depth(std::string_view text, int stop_at = kMaxTomlDepth + 1);

/// The value of one `--set`: a TOML scalar of its type, or the raw text when it is not one TOML
/// value (a text key takes that as the string; other keys refuse it).
struct OverrideValue {
  enum class Kind { Integer, Real, Boolean, String, Raw };  ///< Raw: not a TOML scalar (dates too)
  Kind kind = Kind::Raw;
  std::variant<std::int64_t, double, bool, std::string> value;
};

/// Parses `value` as one TOML value. Throws ScenarioError (message "--set KEY: ...") when it is
/// longer than kMaxOverrideValueBytes, is not valid UTF-8 (a TOML file cannot hold it, so the
/// resolved scenario would not reproduce it), has a newline or carriage return, or is an array or
/// an inline table (no key takes one).
[[nodiscard]] OverrideValue parse_override_value(const std::string& key, const std::string& value);

}  // namespace ehs::scenario

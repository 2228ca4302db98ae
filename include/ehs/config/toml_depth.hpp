// SPDX-License-Identifier: BSD-3-Clause
// The nesting depth of a TOML text, measured without recursion before a parser sees it (toml++
// builds nested tables recursively: a header [a.a. ... .a] of tens of thousands of components
// overflows the stack). The one scanner of both doors that parse TOML: the configuration library
// (config::parse_toml) and the scenario loader (scenario::check_toml_limits, ehs/scenario/toml_limits.hpp,
// which defines what counts as a level).
#pragma once

#include <cstddef>
#include <string_view>

namespace ehs::config {

struct TomlDepth {
  int depth = 0;          ///< the deepest nesting seen, at most stop_at
  std::size_t line = 0;   ///< the line where it was first reached
};

/// Scans `text` up to depth `stop_at` (the scan ends there). Never throws, never recurses.
[[nodiscard]] TomlDepth toml_nesting_depth(std::string_view text, int stop_at) noexcept;

}  // namespace ehs::config

// SPDX-License-Identifier: BSD-3-Clause
// Reading the rows of a rig's log (a CSV with one header row: `ehs replay`, `ehs identify`): the
// fields of a line, trimmed, and a field as a number. The readers that use these name the line and
// the column of a bad value (docs/outputs.md, docs/identification.md).
#pragma once

#include <optional>
#include <string_view>
#include <vector>

namespace ehs::scenario {

/// `s` without leading blanks and tabs and without trailing blanks, tabs and a CR.
[[nodiscard]] std::string_view trim_field(std::string_view s) noexcept;
/// The comma-separated fields of one line, each trimmed (a log's fields are numbers or plain
/// names: no quoting).
[[nodiscard]] std::vector<std::string_view> split_log_line(std::string_view line);
/// The field as a number (a leading '+' allowed; nan, inf as std::from_chars reads them), or
/// nothing if it is empty or not wholly a number.
[[nodiscard]] std::optional<double> parse_log_number(std::string_view s) noexcept;

}  // namespace ehs::scenario

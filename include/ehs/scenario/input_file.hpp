// SPDX-License-Identifier: BSD-3-Clause
// Reading a scenario file by rule: FILE must be a regular file (not a directory, device, FIFO or
// socket) of at most kMaxScenarioFileBytes. Anything else is bad input (ScenarioError, exit 2)
// naming the file and the rule, found before a byte is parsed: a directory does not run the
// defaults, /dev/zero is not read forever, a FIFO does not block.
#pragma once

#include <cstddef>
#include <string>

namespace ehs::scenario {

/// Size cap of a scenario file: 1 MiB (the paper's scenarios are about 4 KiB).
inline constexpr std::size_t kMaxScenarioFileBytes = std::size_t{1} << 20;

/// The whole text of the scenario file `path`. Throws scenario::ScenarioError naming `path` and the rule
/// when it cannot be opened, is not a regular file, or is larger than kMaxScenarioFileBytes.
[[nodiscard]] std::string read_scenario_text(const std::string& path);

}  // namespace ehs::scenario

// SPDX-License-Identifier: BSD-3-Clause
// The report of `ehs tune` as a library call (docs/design-tools.md): the gain procedure of
// Section III (steps 1-6), the observer conditions of Theorem 2 and the sampled design's discrete
// gains, as the TOML text the command prints and the JSON of its --json. Used by the Python
// module (ehs.tune); the same text and numbers as apps/ehs/cmd_tune.cpp.
#pragma once

#include <string>

#include "ehs/analysis/tune.hpp"

namespace ehs::io {

struct TuneRequest {
  std::string file;  ///< scenario file for the plant, Ts, kappa (empty: the defaults)
  double wn_rad_s = 0, zeta = 0;
  double k3 = 350.0, k4 = 1.0, v = 0.001;
  double observer_bandwidth_rad_s = 2000.0, epsilon = 0.1;
  double sample_time_s = 0.0;  ///< 0: the file's, else 1 ms
  double kappa = 0.0;          ///< 0: the file's, else 0.5
  analysis::OperatingRange range;
};

struct TuneReport {
  std::string toml;  ///< what `ehs tune` prints (comments and the [controller]/[observer] tables)
  std::string json;  ///< what `ehs tune --json` writes
};

/// Throws ScenarioError on invalid settings (the message of `ehs tune`).
[[nodiscard]] TuneReport tune_report(const TuneRequest& q);

}  // namespace ehs::io

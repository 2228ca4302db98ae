// SPDX-License-Identifier: BSD-3-Clause
// The report of `ehs tune` as a library call (docs/design-tools.md): the gain procedure of
// Section III (steps 1-6), the observer conditions of Theorem 2 and the sampled design's discrete
// gains, as the TOML text the command prints and the JSON of its --json. Used by the Python
// module (ehs.tune); the same text and numbers as apps/ehs/cmd_tune.cpp.
#pragma once

#include <limits>
#include <string>

#include "ehs/analysis/tune.hpp"

namespace ehs::studies {

struct TuneRequest {
  std::string file;  ///< scenario file for the plant, Ts, kappa (empty: the defaults)
  double wn_rad_s = 0, zeta = 0;
  double k3 = 350.0, k4 = 1.0, v = 0.001;
  double observer_bandwidth_rad_s = 2000.0, epsilon = 0.1;
  /// NaN = not given: the file's, else 1 ms. Given, it must be in axis.sample_time_s's range.
  double sample_time_s = std::numeric_limits<double>::quiet_NaN();
  /// NaN = not given: the file's, else 0.5. Given, it must be in controller.kappa's range ((0, 1] or inf).
  double kappa = std::numeric_limits<double>::quiet_NaN();
  analysis::OperatingRange range;
};

struct TuneReport {
  std::string toml;  ///< what `ehs tune` prints (comments and the [controller]/[observer] tables)
  std::string json;  ///< what `ehs tune --json` writes
};

/// Throws scenario::ScenarioError on invalid settings (the message of `ehs tune`), and on settings whose
/// gains are not finite (e.g. --wn 1e308: k1 k2 = w_n^2 overflows). In the JSON a number that is
/// not finite (only kappa = inf and the k_d bound it gives) is the string "inf" (docs/design-tools.md).
[[nodiscard]] TuneReport tune_report(const TuneRequest& q);

}  // namespace ehs::studies

// SPDX-License-Identifier: BSD-3-Clause
// One run per value of one scenario key (or per pair of two keys' values): `ehs sweep`
// (docs/design-tools.md). Sweeping reference.frequency_Hz gives the tracking error's frequency
// response (steady peak error / amplitude, phase lag) beside the sensitivity function (27).
#pragma once

#include <string>
#include <vector>

#include "ehs/analysis/metrics.hpp"
#include "ehs/studies/montecarlo.hpp"
#include "ehs/results/output.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::studies {

/// "1,2,5" or a range "start:stop:n" (n values, linear) or "start:stop:n:log". Throws scenario::ScenarioError.
[[nodiscard]] std::vector<double> parse_sweep_values(const std::string& text, const std::string& option);

struct SweepPoint {
  double value = 0, value2 = 0;
  DrawOutcome outcome = DrawOutcome::Ok;
  std::string message;
  analysis::TrackingMetrics metrics;
  double phase_lag_s = 0;  ///< output behind the reference over the steady half (NaN if not a sine)
  double reference_frequency_Hz = 0, reference_amplitude_m = 0;
  double k1 = 0, k2 = 0;   ///< of that run's controller, for (27)
  std::string check_verdict;  ///< the pre-flight check's verdict, as `ehs run` records it ("" = not applicable)
};

struct SweepResult {
  std::string file, key, key2;
  std::vector<scenario::Override> base_overrides;
  std::vector<SweepPoint> points;  ///< key2-major: for each value2, every value
};

[[nodiscard]] SweepResult run_sweep(const std::string& file, const std::vector<scenario::Override>& base, const std::string& key,
                                    const std::vector<double>& values, const std::string& key2,
                                    const std::vector<double>& values2, unsigned threads);

/// sweep.csv and sweep.md.
[[nodiscard]] std::vector<results::OutputFile> sweep_files(const SweepResult& r);

}  // namespace ehs::studies

// SPDX-License-Identifier: BSD-3-Clause
// Phase lag of a tracking run, measured rather than assumed: the time shift tau that best aligns
// the output with the reference, output(t) ~ reference(t - tau).
//
//   rho(k) = Pearson correlation of the pairs (reference[i], output[i + k]) over their overlap,
//            k = -K .. K samples, K = floor(max_lag_s / Ts)
//   k*     = argmax rho(k)
//   tau    = (k* + delta) Ts,  delta = (rho(k*-1) - rho(k*+1)) / (2 (rho(k*-1) - 2 rho(k*) + rho(k*+1)))
//
// The last line is the parabola through the three correlations around the peak (refinement below
// one sample). The Pearson form (mean and scale removed per lag) keeps the correlation of a
// sine a cosine of the shift, whatever the overlap, so the parabola has no bias from a shrinking
// window. Positive tau: the output lags the reference.
#pragma once

#include <span>

namespace ehs::analysis {

struct PhaseLagOptions {
  double max_lag_s = 0.5;  ///< lags searched: [-max_lag_s, +max_lag_s]
};

/// The phase lag in seconds (see the header comment). t must be uniformly spaced (relative
/// spacing deviation <= 1e-6) and the three spans of equal length >= 3; max_lag_s must be > 0 and
/// leave at least 3 overlapping samples. Violations throw std::invalid_argument naming the rule.
/// Returns NaN where the lag is not defined: a constant reference or output (zero variance), or
/// a correlation peak at the edge of the searched range (widen max_lag_s).
[[nodiscard]] double phase_lag_s(std::span<const double> t, std::span<const double> reference,
                                 std::span<const double> output, const PhaseLagOptions& options = {});

}  // namespace ehs::analysis

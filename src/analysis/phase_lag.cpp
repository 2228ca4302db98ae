// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/analysis/phase_lag.hpp"

#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace ehs::analysis {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Pearson correlation of (r[i], o[i + k]) over the overlap; NaN if either side is constant.
double correlation_at(std::span<const double> r, std::span<const double> o, long k) {
  const long n = static_cast<long>(r.size());
  const long i0 = k < 0 ? -k : 0;
  const long i1 = k < 0 ? n : n - k;  // exclusive
  const double m = static_cast<double>(i1 - i0);
  double sr = 0, so = 0;
  for (long i = i0; i < i1; ++i) {
    sr += r[static_cast<std::size_t>(i)];
    so += o[static_cast<std::size_t>(i + k)];
  }
  const double mr = sr / m, mo = so / m;
  double srr = 0, soo = 0, sro = 0;
  for (long i = i0; i < i1; ++i) {
    const double a = r[static_cast<std::size_t>(i)] - mr;
    const double b = o[static_cast<std::size_t>(i + k)] - mo;
    srr += a * a;
    soo += b * b;
    sro += a * b;
  }
  if (!(srr > 0.0) || !(soo > 0.0)) return kNaN;
  return sro / std::sqrt(srr * soo);
}

}  // namespace

double phase_lag_s(std::span<const double> t, std::span<const double> reference,
                   std::span<const double> output, const PhaseLagOptions& options) {
  const std::size_t n = t.size();
  if (reference.size() != n || output.size() != n)
    throw std::invalid_argument("phase_lag: t, reference and output must have the same length");
  if (n < 3) throw std::invalid_argument("phase_lag: needs at least 3 samples");
  const double Ts = (t[n - 1] - t[0]) / static_cast<double>(n - 1);
  if (!std::isfinite(Ts) || !(Ts > 0.0))
    throw std::invalid_argument("phase_lag: time stamps must be finite and increasing");
  for (std::size_t i = 1; i < n; ++i) {
    const double dt = t[i] - t[i - 1];
    if (!(std::fabs(dt - Ts) <= 1e-6 * Ts))
      throw std::invalid_argument("phase_lag: time stamps must be uniformly spaced (sample " +
                                  std::to_string(i) + " deviates)");
  }
  if (!std::isfinite(options.max_lag_s) || !(options.max_lag_s > 0.0))
    throw std::invalid_argument("phase_lag: max_lag_s must be finite and > 0");
  const long K = static_cast<long>(std::floor(options.max_lag_s / Ts + 1e-9));
  if (K < 1) throw std::invalid_argument("phase_lag: max_lag_s must be at least one sample");
  if (static_cast<long>(n) - K < 3)
    throw std::invalid_argument("phase_lag: max_lag_s must leave at least 3 overlapping samples");

  std::vector<double> rho(static_cast<std::size_t>(2 * K + 1));
  long best = 0;
  double best_rho = -std::numeric_limits<double>::infinity();
  for (long k = -K; k <= K; ++k) {
    const double c = correlation_at(reference, output, k);
    if (std::isnan(c)) return kNaN;
    rho[static_cast<std::size_t>(k + K)] = c;
    if (c > best_rho) {
      best_rho = c;
      best = k;
    }
  }
  if (best == -K || best == K) return kNaN;  // peak on the edge: no interior maximum
  const double cm = rho[static_cast<std::size_t>(best - 1 + K)];
  const double c0 = rho[static_cast<std::size_t>(best + K)];
  const double cp = rho[static_cast<std::size_t>(best + 1 + K)];
  const double denom = cm - 2.0 * c0 + cp;
  const double delta = denom < 0.0 ? 0.5 * (cm - cp) / denom : 0.0;
  return (static_cast<double>(best) + delta) * Ts;
}

}  // namespace ehs::analysis

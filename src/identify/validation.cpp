// SPDX-License-Identifier: BSD-3-Clause
// The held-out validation of a fit (src/identify/validation.hpp).
#include "validation.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "output_error.hpp"

namespace ehs::identify::detail {

namespace {

// The held-out rows [first, n) of the log, in windows of segment_s (a short remainder joins the
// last), each run free from the state read off the smoothed log (docs/identification.md).
void free_run_errors(const AxisLog& log, std::size_t first, const Model6::Known& known,
                     const std::array<double, Model6::kGroups>& g, const FitOptions& o, std::vector<double>& ey,
                     std::vector<double>& ep, std::size_t& windows) {
  using M6 = Model6;
  const std::size_t n = log.size();
  const double dt = mean_dt(log);
  Shared<M6> sh;
  sh.log = &log;
  sh.known = known;
  rk4_substeps(log, o.max_step_omega / M6::natural_frequency_rad_s(g), sh.substeps);
  // The smoothing of the held-out rows only: no fitted row enters the validation.
  const std::vector<double> part_x(log.position_m.begin() + static_cast<std::ptrdiff_t>(first), log.position_m.end());
  const int hw = std::max(3, o.savgol_half_width);
  const auto xs = savitzky_golay(part_x, dt, hw);
  std::vector<double> ps;
  if (log.has_pressure()) {
    ps = savitzky_golay(std::vector<double>(log.load_pressure_Pa.begin() + static_cast<std::ptrdiff_t>(first),
                                            log.load_pressure_Pa.end()),
                        dt, hw)[0];
  }
  const std::size_t L = std::max<std::size_t>(10, static_cast<std::size_t>(std::llround(o.segment_s / dt)));
  ey.assign(n - first, 0.0);
  ep.assign(log.has_pressure() ? n - first : 0, 0.0);
  windows = 0;
  for (const Segment& w : segments_of(first, n, L)) {
    const std::size_t i = w.begin - first;
    const auto x0 = state_from_log<M6>(known, g, xs[0][i], xs[1][i], xs[2][i], log.has_pressure() ? &ps[i] : nullptr);
    double xe[3];
    // Run free to the window's last sample (no continuity with the next window).
    simulate(sh, Segment{w.begin, w.end, false}, g.data(), x0.data(), xe, [&](std::size_t k, const double* xk) {
      ey[k - first] = xk[0] - log.position_m[k];
      if (log.has_pressure()) ep[k - first] = xk[2] - log.load_pressure_Pa[k];
    });
    ++windows;
  }
}

}  // namespace

Validation validate_model6(const AxisLog& log, std::size_t first, const Model6::Known& known,
                           const std::array<double, Model6::kGroups>& g,
                           const std::array<double, Model6::kGroups>& nominal, const FitOptions& o) {
  Validation v;
  v.first_row = first;
  v.rows = log.size() - first;
  v.t_begin_s = log.t_s[first];
  v.t_end_s = log.t_s.back();
  v.horizon_s = o.segment_s;
  std::vector<double> ey, ep;
  free_run_errors(log, first, known, g, o, ey, ep, v.windows);
  v.position_rms_m = rms_of(ey);
  v.position_max_abs_m = max_abs_of(ey);
  v.pressure_rms_Pa = rms_of(ep);
  v.pressure_max_abs_Pa = max_abs_of(ep);
  v.simulated_position_m.resize(ey.size());
  for (std::size_t i = 0; i < ey.size(); ++i) v.simulated_position_m[i] = ey[i] + log.position_m[first + i];
  v.simulated_pressure_Pa.resize(ep.size());
  for (std::size_t i = 0; i < ep.size(); ++i) v.simulated_pressure_Pa[i] = ep[i] + log.load_pressure_Pa[first + i];
  std::size_t w = 0;
  free_run_errors(log, first, known, nominal, o, ey, ep, w);
  v.nominal_position_rms_m = rms_of(ey);
  v.nominal_position_max_abs_m = max_abs_of(ey);
  return v;
}

}  // namespace ehs::identify::detail

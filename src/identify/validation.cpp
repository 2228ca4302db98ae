// SPDX-License-Identifier: BSD-3-Clause
// The held-out validation of a fit (src/identify/validation.hpp).
#include "validation.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "ehs/identify/model_two_chamber.hpp"
#include "output_error.hpp"

namespace ehs::identify::detail {

namespace {

// The held-out rows [first, n) of the log, in windows of segment_s (a short remainder joins the
// last), each run free from the state read off the smoothed log (docs/identification.md).
template <class M>
void free_run_errors(const AxisLog& log, std::size_t first, const typename M::Known& known,
                     const std::array<double, M::kGroups>& g, const FitOptions& o, std::vector<double>& ey,
                     std::vector<std::vector<double>>& ep, std::size_t& windows) {
  const std::size_t n = log.size();
  const double dt = mean_dt(log);
  Shared<M> sh;
  sh.log = &log;
  sh.known = known;
  const std::size_t nc = M::pressure_channels(log);
  rk4_substeps(log, o.max_step_omega / M::natural_frequency_rad_s(known, g), sh.substeps);
  // The smoothing of the held-out rows only: no fitted row enters the validation.
  const std::vector<double> part_x(log.position_m.begin() + static_cast<std::ptrdiff_t>(first), log.position_m.end());
  const int hw = std::max(3, o.savgol_half_width);
  const auto xs = savitzky_golay(part_x, dt, hw);
  std::vector<std::vector<double>> ps;
  for (std::size_t c = 0; c < nc; ++c) {
    const std::vector<double>& col = M::pressure_column(log, c);
    ps.push_back(savitzky_golay(std::vector<double>(col.begin() + static_cast<std::ptrdiff_t>(first), col.end()), dt,
                                hw)[0]);
  }
  const std::size_t L = std::max<std::size_t>(10, static_cast<std::size_t>(std::llround(o.segment_s / dt)));
  ey.assign(n - first, 0.0);
  ep.assign(nc, std::vector<double>(n - first, 0.0));
  windows = 0;
  for (const Segment& w : segments_of(first, n, L)) {
    const std::size_t i = w.begin - first;
    double p[2] = {0.0, 0.0};
    for (std::size_t c = 0; c < nc; ++c) p[c] = ps[c][i];
    const auto x0 = state_from_log<M>(known, g, xs[0][i], xs[1][i], xs[2][i], nc > 0 ? p : nullptr);
    double xe[M::kStates];
    // Run free to the window's last sample (no continuity with the next window).
    simulate(sh, Segment{w.begin, w.end, false}, g.data(), x0.data(), xe, [&](std::size_t k, const double* xk) {
      ey[k - first] = xk[0] - log.position_m[k];
      for (std::size_t c = 0; c < nc; ++c) ep[c][k - first] = M::pressure_output(xk, c) - M::pressure_column(log, c)[k];
    });
    ++windows;
  }
}

}  // namespace

template <class M>
Validation validate_fit(const AxisLog& log, std::size_t first, const typename M::Known& known,
                        const std::array<double, M::kGroups>& g, const std::array<double, M::kGroups>& nominal,
                        const FitOptions& o) {
  Validation v;
  v.first_row = first;
  v.rows = log.size() - first;
  v.t_begin_s = log.t_s[first];
  v.t_end_s = log.t_s.back();
  v.horizon_s = o.segment_s;
  std::vector<double> ey;
  std::vector<std::vector<double>> ep;
  free_run_errors<M>(log, first, known, g, o, ey, ep, v.windows);
  v.position_rms_m = rms_of(ey);
  v.position_max_abs_m = max_abs_of(ey);
  std::vector<double> ep_all;
  for (const auto& e : ep) ep_all.insert(ep_all.end(), e.begin(), e.end());
  v.pressure_rms_Pa = rms_of(ep_all);
  v.pressure_max_abs_Pa = max_abs_of(ep_all);
  v.simulated_position_m.resize(ey.size());
  for (std::size_t i = 0; i < ey.size(); ++i) v.simulated_position_m[i] = ey[i] + log.position_m[first + i];
  for (std::size_t c = 0; c < ep.size(); ++c) {
    const std::vector<double>& col = M::pressure_column(log, c);
    std::vector<double> sim(ep[c].size());
    for (std::size_t i = 0; i < sim.size(); ++i) sim[i] = ep[c][i] + col[first + i];
    v.simulated_pressures_Pa.push_back(std::move(sim));
  }
  std::size_t w = 0;
  free_run_errors<M>(log, first, known, nominal, o, ey, ep, w);
  v.nominal_position_rms_m = rms_of(ey);
  v.nominal_position_max_abs_m = max_abs_of(ey);
  return v;
}

template Validation validate_fit<Model6>(const AxisLog&, std::size_t, const Model6::Known&,
                                         const std::array<double, Model6::kGroups>&,
                                         const std::array<double, Model6::kGroups>&, const FitOptions&);
template Validation validate_fit<ModelTwoChamber>(const AxisLog&, std::size_t, const ModelTwoChamber::Known&,
                                                  const std::array<double, ModelTwoChamber::kGroups>&,
                                                  const std::array<double, ModelTwoChamber::kGroups>&,
                                                  const FitOptions&);

}  // namespace ehs::identify::detail

// SPDX-License-Identifier: BSD-3-Clause
// `ehs check`'s verdict (docs/design-tools.md): the rules the settings break at Ts, the largest
// spectral radius of the linearised sampled loop (sampled_linearisation.cpp) along the
// trajectory, the delay and gain margins, the current needed.
#include "ehs/analysis/sampled_check.hpp"

#include <chrono>

#include "ehs/sim/run_budget.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "ehs/analysis/metrics.hpp"
#include "ehs/model/normal_form.hpp"

namespace ehs::analysis {

const char* verdict_name(CheckVerdict v) noexcept {
  switch (v) {
    case CheckVerdict::Stable: return "stable";
    case CheckVerdict::Marginal: return "marginal";
    case CheckVerdict::Unstable: return "unstable";
  }
  return "unknown";
}

std::vector<std::string> sampled_rules(const rt::HgesoControllerParams& p, const sim::SampledLoopSpec& spec) {
  std::vector<std::string> out;
  const double Ts = p.axis.sample_time_s;
  const double nyquist = std::numbers::pi / Ts;
  const model::Coefficients ct = model::derive_coefficients(spec.true_params);
  const model::Coefficients cn = model::derive_coefficients(p.model_plant());
  const double wh = std::max(model::hydraulic_natural_frequency_rad_s(ct), model::hydraulic_natural_frequency_rad_s(cn));
  char buf[400];
  if (wh * Ts >= std::numbers::pi) {
    std::snprintf(buf, sizeof buf,
                  "axis.sample_time_s: the hydraulic mode (%.0f rad/s) turns %.2f rad per sample; it must stay "
                  "below pi (the Nyquist frequency, %.0f rad/s)",
                  wh, wh * Ts, nyquist);
    out.emplace_back(buf);
  }
  const double kd = p.kd_bound_rad_s();
  if (!std::isfinite(kd)) {
    std::snprintf(buf, sizeof buf,
                  "controller.kappa: inf (and controller.kd_max_rad_s inf) leaves k_d of (13) unbounded: the e3 pole "
                  "1 - (k3 + k_d) Ts leaves the unit circle once k_d > 2 / Ts - k3 = %.0f rad/s",
                  2.0 / Ts - p.gains.k3);
    out.emplace_back(buf);
  }
  // An unbounded k_d is reported above; the observer rule then uses k3 alone.
  const double fastest = std::max({p.gains.k1, p.gains.k2, p.gains.k3 + (std::isfinite(kd) ? kd : 0.0)});
  for (const auto& [name, k] : {std::pair<const char*, double>{"controller.k1", p.gains.k1}, {"controller.k2", p.gains.k2},
                                {"controller.k3", p.gains.k3}}) {
    if (k * Ts >= 1.0) {
      std::snprintf(buf, sizeof buf, "%s: %s Ts = %.3g >= 1: the error pole 1 - %s Ts of the sampled loop is not in (0, 1)",
                    name, name + 11, k * Ts, name + 11);
      out.emplace_back(buf);
    }
  }
  if (p.observer.bandwidth_rad_s < 2.0 * fastest) {
    std::snprintf(buf, sizeof buf,
                  "observer.bandwidth_rad_s: %.0f rad/s is below 2 x the fastest error pole max(k1, k2, k3 + kd_max) = "
                  "%.0f rad/s: the estimate lags the loop it closes",
                  p.observer.bandwidth_rad_s, fastest);
    out.emplace_back(buf);
  }
  if (p.observer.bandwidth_rad_s * Ts > 5.0) {
    std::snprintf(buf, sizeof buf, "observer.bandwidth_rad_s: omega_o Ts = %.2f > 5: the observer is nearly dead beat "
                  "and passes the ADC's quantisation straight to d_hat", p.observer.bandwidth_rad_s * Ts);
    out.emplace_back(buf);
  }
  return out;
}

namespace {
SampledCheckReport check_on(const SampledLoopLinearisation& lin, const rt::HgesoControllerParams& p,
                            const sim::SampledLoopSpec& spec, const SampledCheckOptions& o);
// When this thread's check began (the budget counts the linearisation's simulation too).
std::chrono::steady_clock::time_point& check_started() {
  thread_local std::chrono::steady_clock::time_point t;
  return t;
}
// Throws CheckBudgetSpent once the check has run longer than o.max_wall_time_s.
void check_budget(const SampledCheckOptions& o) {
  if (sim::stop_requested().load(std::memory_order_relaxed)) throw CheckBudgetSpent("check: interrupted (a stop was requested)");
  if (!(o.max_wall_time_s < std::numeric_limits<double>::infinity())) return;
  const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - check_started()).count();
  if (el > o.max_wall_time_s) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "check: wall-time budget spent after %.3g s (sim.max_wall_time_s = %g s)", el,
                  o.max_wall_time_s);
    throw CheckBudgetSpent(buf);
  }
}
}

SampledCheckReport check_sampled_loop(const rt::HgesoControllerParams& p, const sim::SampledLoopSpec& spec,
                                      const SampledCheckOptions& o) {
  check_started() = std::chrono::steady_clock::now();
  return check_on(SampledLoopLinearisation(p, spec, o.along_reference, o.simulate), p, spec, o);
}

SampledCheckReport check_sampled_loop(const rt::HgesoControllerParams& p, const sim::SampledLoopSpec& spec,
                                      const sim::RunResult& run, const SampledCheckOptions& o) {
  check_started() = std::chrono::steady_clock::now();
  return check_on(SampledLoopLinearisation(p, spec, run, o.along_reference), p, spec, o);
}

namespace {

/// The facts of the trajectory the check linearises along: completion, saturation, current.
SampledCheckReport trajectory_facts(const SampledLoopLinearisation& lin, const rt::HgesoControllerParams& p,
                                    const sim::SampledLoopSpec& spec) {
  SampledCheckReport r;
  const double Ts = p.axis.sample_time_s;
  r.sample_time_s = Ts;
  r.kd_bound_rad_s = p.kd_bound_rad_s();
  r.rated_current_mA = p.axis.rated_current_mA;
  r.broken_rules = sampled_rules(p, spec);
  const auto& run = lin.trajectory();
  r.trajectory_completed = run.status == sim::RunStatus::Completed;
  r.trajectory_message = run.message;
  r.saturated_samples = run.stats.saturated_samples;
  if (!run.trace.empty()) r.steady_peak_error_m = tracking_metrics(run.trace).steady_peak_error_m;
  // After the first tenth: the start-up transient is the observer converging, not the design.
  const std::size_t first = std::max<std::size_t>(1, lin.points().size() / 10);
  for (std::size_t k = first; k < lin.points().size(); ++k) {
    r.max_current_mA = std::max(r.max_current_mA, std::abs(lin.points()[k].u));
  }
  for (std::size_t k = std::max<std::size_t>(1, run.trace.size() / 10); k < run.trace.size(); ++k) r.max_current_mA = std::max(r.max_current_mA, std::abs(run.trace[k].u));

  return r;
}

/// The windowed spectral radius at up to o.points instants after the first tenth; returns the
/// sample indices used.
std::vector<std::size_t> radii(const SampledLoopLinearisation& lin, const SampledCheckOptions& o, SampledCheckReport& r) {
  const std::size_t usable = lin.usable_samples();
  const std::size_t first = std::max<std::size_t>(1, lin.points().size() / 10);
  std::vector<std::size_t> pts;
  if (usable > first) {
    const std::size_t span = usable - first > o.window ? usable - first - o.window : 1;
    const std::size_t n = std::min(o.points, span);
    for (std::size_t i = 0; i < n; ++i) pts.push_back(first + span * i / n);
  }
  const double base = lin.base_delay_s();
  for (std::size_t k : pts) {
    check_budget(o);
    const double rho = lin.window_radius(k, o.window, 1.0, base, o.relative_step);
    r.times_s.push_back(lin.points()[k].t);
    r.radii.push_back(rho);
    if (!(rho <= r.max_spectral_radius)) {
      r.max_spectral_radius = rho;
      r.time_of_max_s = lin.points()[k].t;
    }
  }
  if (!r.radii.empty()) {
    std::vector<double> sorted = r.radii;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<long>(sorted.size() / 2), sorted.end());
    r.median_spectral_radius = sorted[sorted.size() / 2];
  }
  return pts;
}

/// The delay margin and the gain margins on b_u at the points `pts` (and the worst of them).
void margins(const SampledLoopLinearisation& lin, const SampledCheckOptions& o, const std::vector<std::size_t>& pts,
             SampledCheckReport& r) {
  const double Ts = r.sample_time_s;
  const double base = lin.base_delay_s();
  {
    std::vector<std::size_t> mp;
    const std::size_t n = std::min(o.margin_points, pts.size());
    for (std::size_t i = 0; i < n; ++i) mp.push_back(pts[pts.size() * i / n]);
    // The worst point is always among them.
    for (std::size_t i = 0; i < pts.size(); ++i) {
      if (r.radii[i] == r.max_spectral_radius) mp.push_back(pts[i]);
    }
    auto worst = [&](double gain, double delay) {
      double m = 0.0;
      for (std::size_t k : mp) {
        check_budget(o);
        const double rho = lin.window_radius(k, o.window, gain, delay, o.relative_step);
        if (!(rho <= m)) m = rho;
        if (!(m < 1.0)) break;
      }
      return m;
    };
    auto stable = [&](double gain, double delay) { return worst(gain, delay) < 1.0; };
    if (stable(1.0, base)) {
      // Delay margin: scan in quarter samples, then bisect the crossing.
      double lo = 0.0, hi = -1.0;
      for (double dd = 0.25; dd <= kMaxDelayMarginSamples + 1e-9; dd += 0.25) {
        if (stable(1.0, base + dd * Ts)) lo = dd;
        else {
          hi = dd;
          break;
        }
      }
      if (hi > 0.0) {
        for (int it = 0; it < 6; ++it) {
          const double mid = 0.5 * (lo + hi);
          (stable(1.0, base + mid * Ts) ? lo : hi) = mid;
        }
      }
      r.delay_margin_s = lo * Ts;
      // Gain margins on b_u (log bisection).
      auto margin = [&](double limit) {
        if (stable(limit, base)) return limit;
        double a = 0.0, b = std::log(limit);  // stable at exp(a), not at exp(b)
        for (int it = 0; it < 9; ++it) {
          const double mid = 0.5 * (a + b);
          (stable(std::exp(mid), base) ? a : b) = mid;
        }
        return std::exp(a);
      };
      r.gain_margin_high = margin(kMaxGainMargin);
      r.gain_margin_low = margin(1.0 / kMaxGainMargin);
    } else {
      r.delay_margin_s = 0.0;
      r.gain_margin_low = 1.0;
      r.gain_margin_high = 1.0;
    }
  }
}

/// The verdict and its reasons from the report's numbers.
void verdict(const SampledCheckOptions& o, SampledCheckReport& r) {
  const double Ts = r.sample_time_s;
  // Verdict.
  char buf[400];
  bool unstable = false, marginal = false;
  if (!r.trajectory_completed) {
    unstable = true;
    r.reasons.push_back("the simulated trajectory stopped: " + r.trajectory_message);
  }
  if (!(r.max_spectral_radius < 1.0)) {
    unstable = true;
    std::snprintf(buf, sizeof buf, "spectral radius of the linearised sampled loop %.4g >= 1 (at t = %.4g s)",
                  r.max_spectral_radius, r.time_of_max_s);
    r.reasons.emplace_back(buf);
  } else if (r.max_spectral_radius >= o.marginal_radius) {
    marginal = true;
    std::snprintf(buf, sizeof buf, "spectral radius %.4g is within %.2g of 1 (at t = %.4g s)", r.max_spectral_radius,
                  1.0 - o.marginal_radius, r.time_of_max_s);
    r.reasons.emplace_back(buf);
  }
  if (o.margins && !unstable) {
    if (r.delay_margin_s < o.min_delay_margin_samples * Ts) {
      marginal = true;
      std::snprintf(buf, sizeof buf, "delay margin %.3g ms is below %.2g sample periods", r.delay_margin_s * 1e3,
                    o.min_delay_margin_samples);
      r.reasons.emplace_back(buf);
    }
    if (r.gain_margin_high < o.min_gain_margin || r.gain_margin_low > 1.0 / o.min_gain_margin) {
      marginal = true;
      std::snprintf(buf, sizeof buf, "gain margin on b_u [%.3g, %.3g] is narrower than [1/%.3g, %.3g]",
                    r.gain_margin_low, r.gain_margin_high, o.min_gain_margin, o.min_gain_margin);
      r.reasons.emplace_back(buf);
    }
  }
  if (r.max_current_mA > r.rated_current_mA * (1.0 - 1e-9) && r.rated_current_mA > 0.0) {
    marginal = true;
    std::snprintf(buf, sizeof buf, "the current needed reaches the rated current %.4g mA after start-up (%zu saturated samples)",
                  r.rated_current_mA, r.saturated_samples);
    r.reasons.emplace_back(buf);
  }
  for (const auto& rule : r.broken_rules) {
    marginal = true;
    r.reasons.push_back("rule: " + rule);
  }
  r.verdict = unstable ? CheckVerdict::Unstable : marginal ? CheckVerdict::Marginal : CheckVerdict::Stable;
}

SampledCheckReport check_on(const SampledLoopLinearisation& lin, const rt::HgesoControllerParams& p,
                            const sim::SampledLoopSpec& spec, const SampledCheckOptions& o) {
  SampledCheckReport r = trajectory_facts(lin, p, spec);
  const std::vector<std::size_t> pts = radii(lin, o, r);
  if (o.margins && !pts.empty()) margins(lin, o, pts, r);
  verdict(o, r);
  return r;
}
}  // namespace

}  // namespace ehs::analysis

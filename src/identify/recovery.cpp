// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/identify/recovery.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "ehs/identify/identify.hpp"
#include "ehs/identify/model_two_chamber.hpp"
#include "ehs/sim/sensors.hpp"

namespace ehs::identify {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

}  // namespace

namespace {

// Draw i: the true plant (its numbers depend only on (seed, i): uniform in [-relative, relative]
// per parameter; a two-chamber plant's datasheet valve flow too), its experiment and the fit.
RecoveryDraw run_draw(const scenario::Scenario& base, const RecoveryOptions& o, std::size_t i, bool tc) {
  scenario::Scenario s = base;
  s.uncertainty = sim::Uncertainty{};
  std::mt19937_64 gen(sim::stream_seed(o.seed, i));
  param::for_each_number(s.uncertainty.rel, [&](const param::Info& info, double& x) {
    const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;
    // Given: the bore and area ratio (the drawing), the supply (its gauge).
    if (info.name == "Ap" || info.name == "Ps" || info.name == "area_ratio") return;
    x = o.relative * (2.0 * u - 1.0);
  });
  s.sim.seed = static_cast<std::int64_t>(sim::stream_seed(o.seed, 1000 + i) >> 1);
  s.sensors.position.noise_std_m = o.position_noise_m;
  s.sensors.pressure.noise_std_Pa = o.pressure_noise_Pa;
  RecoveryDraw d;
  d.index = i;
  const model::PlantParams truth = s.uncertainty.apply(s.plant);
  scenario::Scenario simulated = s;
  if (tc && s.true_plant.valve.sizing == sim::ValveSizing::Datasheet) {
    const double u = static_cast<double>(gen() >> 11) * 0x1.0p-53;
    simulated.true_plant.valve.rated_flow_m3_per_s *= 1.0 + o.relative * (2.0 * u - 1.0);
  }
  if (tc) {
    const auto tg = ModelTwoChamber::groups_of(truth, simulated.true_plant, s.friction, s.load.value_N);
    d.truth.assign(tg.begin(), tg.end());
  } else {
    const auto tg = Model6::groups_of(truth, s.load.value_N);
    d.truth.assign(tg.begin(), tg.end());
  }
  const ExcitationRun run = run_excitation(simulated, o.excitation);
  for (double x : run.x1_true_m) d.max_abs_position_m = std::max(d.max_abs_position_m, std::abs(x));
  if (!run.completed) {
    d.error = "excitation stopped: " + run.message;
    return d;
  }
  try {
    const FitResult f =
        tc ? fit_two_chamber(run.log, ModelTwoChamber::known_of(s),
                             ModelTwoChamber::groups_of(s.plant, s.true_plant, s.friction, s.load.value_N), o.fit)
           : fit_model6(run.log, known_of(s), nominal_groups(s), o.fit);
    for (const auto& g : f.groups) {
      d.estimate.push_back(g.value);
      d.ci_lo.push_back(g.ci95_lo);
      d.ci_hi.push_back(g.ci95_hi);
    }
    d.fit_time_s = f.solve_time_s;
  } catch (const IdentifyError& e) {
    d.error = e.what();
  }
  return d;
}

}  // namespace

RecoveryStudy run_recovery_study(const scenario::Scenario& base, const RecoveryOptions& o) {
  if (o.draws < 1) throw scenario::ScenarioError("recovery: draws must be >= 1");
  if (!(o.relative >= 0.0 && o.relative < 1.0))
    throw scenario::ScenarioError("recovery: relative must be in [0, 1)");
  if (!(o.position_noise_m >= 0.0) || !(o.pressure_noise_Pa >= 0.0)) {
    throw scenario::ScenarioError("recovery: the noise levels must be >= 0");
  }
  RecoveryStudy study;
  study.options = o;
  // A two-chamber true plant: the two-chamber model's groups are fitted (the truth is defined for
  // them), from a log with both chamber pressures; the valve's datasheet flow is drawn as well
  // (uncertainty.kv does not reach a datasheet-sized valve).
  const bool tc = base.true_plant.model == sim::PlantModel::TwoChamber;
  RecoveryOptions ot = o;
  if (tc) {
    ot.excitation.log_chamber_pressures = true;
    ot.fit.model = FitModel::TwoChamber;
  }
  const std::size_t n_groups = tc ? ModelTwoChamber::kGroups : Model6::kGroups;
  for (std::size_t k = 0; k < n_groups; ++k)
    study.group_names.emplace_back(tc ? ModelTwoChamber::kInfo[k].name : Model6::kInfo[k].name);
  study.half_stroke_m = 0.5 * base.axis.stroke_m;
  std::vector<double> times;
  for (std::size_t i = 0; i < o.draws; ++i) {
    RecoveryDraw d = run_draw(base, ot, i, tc);
    study.max_abs_position_m = std::max(study.max_abs_position_m, d.max_abs_position_m);
    if (d.error.empty()) times.push_back(d.fit_time_s);
    study.draws.push_back(std::move(d));
  }
  const double load_floor = 0.01 * base.plant.Ap_m2 * base.plant.Ps_Pa;
  std::vector<bool> log_group;
  for (std::size_t k = 0; k < n_groups; ++k)
    log_group.push_back(tc ? ModelTwoChamber::kInfo[k].log_parameter : Model6::kInfo[k].log_parameter);
  for (std::size_t k = 0; k < n_groups; ++k) {
    GroupSummary g;
    g.name = study.group_names[k];
    std::vector<double> errs;
    for (const auto& d : study.draws) {
      if (!d.error.empty()) continue;
      // A group whose truth is 0 (no spring) is given as 0: no error. A load is judged against
      // the force scale of the axis, 0.01 A_p P_s, where it is smaller (as its standard error).
      const double diff = std::abs(d.estimate[k] - d.truth[k]);
      const double scale = log_group[k] ? std::abs(d.truth[k]) : std::max(std::abs(d.truth[k]), load_floor);
      const double e = scale != 0.0 ? diff / scale : (diff == 0.0 ? 0.0 : INFINITY);
      errs.push_back(e);
      g.worst_abs_rel_error = std::max(g.worst_abs_rel_error, e);
      g.covered += d.truth[k] >= d.ci_lo[k] && d.truth[k] <= d.ci_hi[k];
      ++g.counted;
    }
    g.median_abs_rel_error = median(errs);
    study.groups.push_back(g);
  }
  study.median_fit_time_s = median(times);
  return study;
}

std::string recovery_verdict(const GroupSummary& g, std::size_t draws) {
  std::string why;
  auto add = [&](const std::string& w) { why += (why.empty() ? "" : "; ") + w; };
  if (g.counted < draws) add(fmt::format("{} of {} draws refused or failed", draws - g.counted, draws));
  if (g.counted == 0) return "not met: " + why;
  if (g.median_abs_rel_error > kRecoveryMedianTarget)
    add(fmt::format("median {:.3g} % > {:g} %", 100.0 * g.median_abs_rel_error, 100.0 * kRecoveryMedianTarget));
  if (g.worst_abs_rel_error > kRecoveryWorstTarget)
    add(fmt::format("worst {:.3g} % > {:g} %", 100.0 * g.worst_abs_rel_error, 100.0 * kRecoveryWorstTarget));
  if (static_cast<double>(g.covered) < kRecoveryCoverageTarget * static_cast<double>(g.counted) - 1e-9)
    add(fmt::format("interval {} of {} < {:g} %", g.covered, g.counted, 100.0 * kRecoveryCoverageTarget));
  return why.empty() ? "met" : "not met: " + why;
}

std::string recovery_markdown(const RecoveryStudy& r) {
  const auto& o = r.options;
  std::size_t failed = 0;
  for (const auto& d : r.draws) failed += !d.error.empty();
  const char* signal = "chirp";
  switch (o.excitation.signal) {
    case ExcitationSignal::Chirp: signal = "chirp"; break;
    case ExcitationSignal::Multisine: signal = "multisine"; break;
    case ExcitationSignal::Prbs: signal = "prbs"; break;
    case ExcitationSignal::VelocityRamps: signal = "velocity_ramps"; break;
  }
  std::string t = fmt::format(
      "{} draws (seed {}), plant parameters uniform within +-{:g} % (A_p, P_s given{}), {} excitation of {:g} "
      "mA over "
      "{:g}-{:g} Hz for {:g} s, position noise {:g} um before the ADC, pressure noise {:g} kPa; {} draws "
      "refused or "
      "failed; median fit time {:.2f} s; the piston's largest excursion {:.3g} mm (half the stroke: {:.3g} mm).\n\n",
      r.draws.size(), o.seed, 100.0 * o.relative,
      r.group_names.size() == ModelTwoChamber::kGroups ? "; the two-chamber fit, with the valve's rated flow drawn too" : "",
      signal, o.excitation.amplitude_mA,
      o.excitation.f_start_Hz, o.excitation.f_end_Hz, o.excitation.duration_s, o.position_noise_m * 1e6,
      o.pressure_noise_Pa * 1e-3, failed, r.median_fit_time_s, r.max_abs_position_m * 1e3, r.half_stroke_m * 1e3);
  t += "| group | median relative error | worst relative error | 95 % interval holds the truth | targets |\n";
  t += "|---|---|---|---|---|\n";
  std::string missed;
  for (const auto& g : r.groups) {
    t += fmt::format("| {} | {:.3f} % | {:.3f} % | {} of {} | {} |\n", g.name, 100.0 * g.median_abs_rel_error,
                     100.0 * g.worst_abs_rel_error, g.covered, g.counted, recovery_verdict(g, r.draws.size()));
    if (recovery_verdict(g, r.draws.size()) != "met") missed += (missed.empty() ? "" : ", ") + g.name;
  }
  t += fmt::format(
      "\nTargets (docs/identification.md): median <= {:g} %, worst <= {:g} %, the 95 % interval holds the truth in "
      "at least {:g} % of the draws, every draw identified. {}\n",
      100.0 * kRecoveryMedianTarget, 100.0 * kRecoveryWorstTarget, 100.0 * kRecoveryCoverageTarget,
      missed.empty() ? std::string("Met by every group.")
                     : "Not met by " + missed + ": not identified to these targets from this experiment.");
  return t;
}

std::string recovery_csv(const RecoveryStudy& r) {
  std::string t = "draw,group,truth,estimate,relative_error,ci95_lo,ci95_hi,covered,fit_time_s,max_abs_position_m,error\n";
  for (const auto& d : r.draws) {
    for (std::size_t k = 0; k < r.group_names.size(); ++k) {
      if (d.error.empty()) {
        t += fmt::format("{},{},{:.10g},{:.10g},{:.6g},{:.10g},{:.10g},{},{:.4f},{:.6g},\n", d.index,
                         r.group_names[k], d.truth[k], d.estimate[k],
                         d.truth[k] != 0.0 ? (d.estimate[k] - d.truth[k]) / d.truth[k] : d.estimate[k] - d.truth[k], d.ci_lo[k], d.ci_hi[k],
                         d.truth[k] >= d.ci_lo[k] && d.truth[k] <= d.ci_hi[k] ? 1 : 0, d.fit_time_s,
                         d.max_abs_position_m);
      } else {
        std::string e = d.error;
        std::replace(e.begin(), e.end(), ',', ';');
        std::replace(e.begin(), e.end(), '"', '\'');
        t += fmt::format("{},{},{:.10g},,,,,,,{:.6g},\"{}\"\n", d.index, r.group_names[k], d.truth[k],
                         d.max_abs_position_m, e);
      }
    }
  }
  return t;
}

}  // namespace ehs::identify

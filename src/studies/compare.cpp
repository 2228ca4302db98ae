// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/studies/compare.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "ehs/results/json_text.hpp"

namespace ehs::studies {
namespace {

std::string num(double v, double scale, int decimals) {
  if (!std::isfinite(v)) return "n/a";
  return fmt::format("{:.{}f}", v * scale, decimals);
}

}  // namespace

std::vector<ComparedRun> compare_controllers(const scenario::Scenario& s, const std::vector<std::string>& types) {
  if (s.sim.mode != scenario::SimMode::Sampled) {
    throw scenario::ScenarioError(s.name + ": sim.mode: a comparison runs sampled controllers; set sim.mode = \"sampled\"");
  }
  std::vector<ComparedRun> runs;
  for (const std::string& t : types) {
    ComparedRun r;
    r.scenario = s;
    r.scenario.controller.type = t;
    RunOptions options;
    options.comparison = true;  // keeps the steady part's (t, x1d, x1) for the phase lag, nothing else
    r.outcome = run_scenario(r.scenario, options);  // scenario::make_controller validates the scenario with this type
    r.metrics = r.outcome.comparison;
    runs.push_back(std::move(r));
  }
  return runs;
}

std::string comparison_markdown(const scenario::Scenario& s, const std::vector<ComparedRun>& runs) {
  std::string md = fmt::format("# Controller comparison: {}\n\n{}\n\n", s.name, s.description);
  md += fmt::format(
      "Sampled loop, Ts = {} ms; every controller sees the same plant, sensors and noise (seed {}). Steady = the "
      "second half of the run. Phase lag: the time shift that best aligns x1 with x1d (cross-correlation over the "
      "steady part, refined below one sample). Current TV: total variation sum |u_k - u_(k-1)| (chattering).\n\n",
      s.axis.sample_time_s * 1e3, s.sim.seed);
  md += "| controller | peak error [mm] | steady peak error [mm] | RMS error [mm] | steady RMS [mm] | phase lag [ms] "
        "| peak current [mA] | current TV [mA] | steady current TV [mA] | completed |\n"
        "|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : runs) {
    const auto& m = r.metrics;
    md += fmt::format("| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
                      r.scenario.controller.type, num(m.peak_error_m, 1e3, 4),
                      num(m.steady_peak_error_m, 1e3, 4), num(m.rms_error_m, 1e3, 4),
                      num(m.steady_rms_error_m, 1e3, 4), num(m.phase_lag_s, 1e3, 2), num(m.peak_current_mA, 1, 2),
                      num(m.current_total_variation_mA, 1, 0), num(m.steady_current_total_variation_mA, 1, 0),
                      m.completed ? "yes" : "no: " + m.message);
  }
  const ComparedRun* proposed = nullptr;
  for (const auto& r : runs) {
    if (r.scenario.controller.type == "proposed") proposed = &r;
  }
  bool header = false;
  for (const auto& r : runs) {
    if (proposed == nullptr || !scenario::is_backstepping(r.scenario.controller.type)) continue;
    if (!header) {
      md += "\nPeak-error ratios, proposed / backstepping (the paper's Table II: 0.39 mm / 1.11 mm = 0.35; "
            "phase lag 0.13 s proposed, 0.17 s backstepping):\n\n";
      header = true;
    }
    md += fmt::format("- proposed / {}: peak {}, steady peak {}\n", r.scenario.controller.type,
                      num(analysis::peak_error_ratio(proposed->metrics, r.metrics), 1, 3),
                      num(proposed->metrics.steady_peak_error_m / r.metrics.steady_peak_error_m, 1, 3));
  }
  md += "\nEach controller's run is in `<controller>/` (trace.csv, trace.columns.json, metrics.json, scenario.toml: "
        "`ehs run` of it reproduces the run).\n";
  return md;
}

std::string comparison_json(const scenario::Scenario& s, const std::vector<ComparedRun>& runs) {
  nlohmann::json root{{"scenario", s.name}, {"sample_time_s", s.axis.sample_time_s}};
  nlohmann::json list = nlohmann::json::array();
  for (const auto& r : runs) {
    const auto& m = r.metrics;
    nlohmann::json t{{"controller", r.scenario.controller.type},
                     {"label", std::string(scenario::controller(r.scenario.controller.type).label)},
                     {"completed", m.completed}};
    if (!m.completed) t["message"] = m.message;
    // JSON has no NaN: an undefined value (e.g. the lag of a constant reference) is left out.
    const std::pair<const char*, double> numbers[] = {
        {"peak_error_m", m.peak_error_m},
        {"steady_peak_error_m", m.steady_peak_error_m},
        {"rms_error_m", m.rms_error_m},
        {"steady_rms_error_m", m.steady_rms_error_m},
        {"phase_lag_s", m.phase_lag_s},
        {"peak_current_mA", m.peak_current_mA},
        {"current_total_variation_mA", m.current_total_variation_mA},
        {"steady_current_total_variation_mA", m.steady_current_total_variation_mA},
        {"duration_s", m.duration_s},
        {"wall_time_s", r.outcome.wall_time_s}};
    for (const auto& [k, v] : numbers) {
      if (std::isfinite(v)) t[k] = v;
    }
    list.push_back(std::move(t));
  }
  root["controllers"] = std::move(list);
  return results::json_text(root);
}

std::vector<results::OutputFile> comparison_files(const scenario::Scenario& s, const std::vector<ComparedRun>& runs,
                                         const std::string& prefix) {
  std::vector<results::OutputFile> out{{prefix + "comparison.md", comparison_markdown(s, runs)},
                              {prefix + "comparison.json", comparison_json(s, runs)}};
  for (const auto& r : runs) {
    const std::string dir = prefix + r.scenario.controller.type + "/";
    for (auto& f : run_files(r.scenario, r.outcome, dir)) out.push_back(std::move(f));
  }
  return out;
}

}  // namespace ehs::studies

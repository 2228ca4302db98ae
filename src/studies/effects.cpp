// SPDX-License-Identifier: BSD-3-Clause
// `ehs effects` (effects.hpp): the scenario's controllers on the two-chamber plant, each effect of
// a real axis alone and all together.
#include "ehs/studies/effects.hpp"

#include <fmt/format.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "ehs/results/csv.hpp"
#include "ehs/results/json_text.hpp"

namespace ehs::studies {

std::vector<scenario::Override> effects_base() {
  return {{"true_plant.model", "two_chamber"},
          {"true_plant.cylinder.chamber_volumes", "mid_stroke"},
          {"actuator.spool.order", "0"},
          {"true_plant.valve.sizing", "paper"}};
}

namespace {

std::vector<scenario::Override> valve(const char* hz) {
  return {{"actuator.spool.order", "2"}, {"actuator.spool.bandwidth_Hz", hz}, {"actuator.spool.damping", "0.7"}};
}
std::vector<scenario::Override> laps(const char* v) {
  return {{"true_plant.valve.lap_PA", v}, {"true_plant.valve.lap_BT", v}, {"true_plant.valve.lap_PB", v},
          {"true_plant.valve.lap_AT", v}};
}

std::vector<Effect> list_for(const scenario::Scenario& s) {
  // Hoses: each as large again as half the plant's volume (V_t/4 a side), steel-braided.
  const std::string hose = fmt::format("{:.6g}", 0.25 * s.plant.Vt_m3);
  std::vector<Effect> e = {
      {"valve 50 Hz", "spool of order 2, -90 deg at 50 Hz, damping 0.7", valve("50")},
      {"valve 100 Hz", "spool of order 2, -90 deg at 100 Hz, damping 0.7", valve("100")},
      {"valve 200 Hz", "spool of order 2, -90 deg at 200 Hz, damping 0.7", valve("200")},
      {"air 0.5 %", "entrained air, 0.5 % by volume at atmospheric pressure", {{"true_plant.fluid.air_fraction", "0.005"}}},
      {"air 2 %", "entrained air, 2 % by volume at atmospheric pressure", {{"true_plant.fluid.air_fraction", "0.02"}}},
      {"hoses", "a hose of V_t/4 on each port (" + hose + " m^3), walls 1 GPa",
       {{"true_plant.cylinder.hose_volume_A_m3", hose},
        {"true_plant.cylinder.hose_volume_B_m3", hose},
        {"true_plant.fluid.beta_hose_Pa", "1e9"}}},
      {"lap +2 %", "every edge overlapped by 2 % of the rated opening (dead band)", laps("0.02")},
      {"lap -2 %", "every edge underlapped by 2 % of the rated opening (null flow)", laps("-0.02")},
      {"volumes vary", "chamber volumes vary with the piston (not frozen at mid-stroke)",
       {{"true_plant.cylinder.chamber_volumes", "stroke"}}},
      {"single rod", "the simulated cylinder's area ratio 0.6 x the model's (the controller keeps its model)",
       {{"uncertainty.area_ratio", "-0.4"}}},
      {"sensor filter 100 Hz", "first-order low-pass of the position sensor at 100 Hz",
       {{"sensors.position.filter_Hz", "100"}}},
      {"delay 1 sample", "one sample between the controller and the valve (fieldbus)", {{"sim.delay_samples", "1"}}},
  };
  Effect all{"all together", "valve 100 Hz, air 0.5 %, hoses, lap +2 %, volumes vary, single rod, filter, delay", {}};
  for (const char* name : {"valve 100 Hz", "air 0.5 %", "hoses", "lap +2 %", "volumes vary", "single rod",
                           "sensor filter 100 Hz", "delay 1 sample"}) {
    for (const auto& x : e) {
      if (x.name == name) all.overrides.insert(all.overrides.end(), x.overrides.begin(), x.overrides.end());
    }
  }
  e.push_back(std::move(all));
  return e;
}

}  // namespace

std::vector<Effect> effects_list() { return list_for(scenario::Scenario{}); }

EffectsResult run_effects(const std::string& file, const std::vector<scenario::Override>& overrides,
                          const std::vector<std::string>& controllers,
                          const std::function<void(std::size_t, std::size_t)>& progress) {
  EffectsResult r;
  r.scenario_file = file;
  r.controllers = controllers;
  std::vector<scenario::Override> base = overrides;
  const std::vector<scenario::Override> b = effects_base();
  base.insert(base.end(), b.begin(), b.end());
  const scenario::Scenario s0 = scenario::load_scenario(file, base);
  std::vector<Effect> effects = {{"base", "the two-chamber plant in the limit of (6)", {}}};
  for (auto& e : list_for(s0)) effects.push_back(std::move(e));
  // Every effect's scenario is loaded (and so validated) before any run.
  std::vector<scenario::Scenario> scenarios;
  for (const auto& e : effects) {
    std::vector<scenario::Override> o = base;
    o.insert(o.end(), e.overrides.begin(), e.overrides.end());
    try {
      scenarios.push_back(scenario::load_scenario(file, o));
    } catch (const scenario::ScenarioError& x) {
      throw scenario::ScenarioError("effect \"" + e.name + "\": " + x.what());
    }
  }
  const std::size_t total = effects.size() * controllers.size();
  std::size_t done = 0;
  for (std::size_t i = 0; i < effects.size(); ++i) {
    EffectRow row{effects[i], {}};
    for (const auto& c : controllers) {
      auto one = compare_controllers(scenarios[i], {c});
      row.runs.push_back(std::move(one.front()));
      row.runs.back().outcome.result.trace.clear();  // the table needs the metrics only
      if (progress) progress(++done, total);
    }
    r.rows.push_back(std::move(row));
  }
  return r;
}

namespace {

std::string um(double m) { return std::isfinite(m) ? fmt::format("{:.4g}", m * 1e6) : "-"; }
std::string ms(double s) { return std::isfinite(s) ? fmt::format("{:.3g}", s * 1e3) : "-"; }

std::string markdown(const EffectsResult& r) {
  std::string md = "# Effects of a real axis on the design\n\n";
  md += fmt::format("Scenario `{}` on the two-chamber plant (docs/fidelity.md). Base: the plant in the limit of (6) "
                    "(critically lapped, ideal spool, no air or hoses, volumes frozen at mid-stroke); each row switches "
                    "one effect on, the last all of them. Steady peak error = max |x1 - x1d| over the second half "
                    "[um]; peak current = max |u| [mA]; lag = the tracking phase lag [ms]. A run that stopped early "
                    "is marked *stopped*.\n\n",
                    r.scenario_file);
  md += "| effect |";
  for (const auto& c : r.controllers) md += fmt::format(" {0} steady peak [um] | {0} peak current [mA] | {0} lag [ms] |", c);
  md += "\n|---|";
  for (std::size_t i = 0; i < r.controllers.size(); ++i) md += "---|---|---|";
  md += "\n";
  for (const auto& row : r.rows) {
    md += "| " + row.effect.name + " |";
    for (const auto& run : row.runs) {
      const auto& m = run.metrics;
      md += fmt::format(" {}{} | {:.3g} | {} |", um(m.steady_peak_error_m), m.completed ? "" : " *stopped*",
                        m.peak_current_mA, ms(m.phase_lag_s));
    }
    md += "\n";
  }
  md += "\n## The effects\n\n";
  for (const auto& row : r.rows) {
    std::string sets;
    for (const auto& o : row.effect.overrides) sets += " --set " + o.key + "=" + o.value;
    md += fmt::format("- **{}**: {}.{}\n", row.effect.name, row.effect.what,
                      sets.empty() ? std::string() : " `" + sets.substr(1) + "`");
  }
  md += "\nEvery run is `ehs run` of the scenario with the base's and the effect's `--set` lines "
        "(base: `";
  for (const auto& o : effects_base()) md += "--set " + o.key + "=" + o.value + " ";
  md.back() = '`';
  md += ") and `--set controller.type=NAME`.\n";
  return md;
}

std::string csv(const EffectsResult& r) {
  results::CsvWriter out;
  for (const char* h : {"effect", "controller", "completed", "steady_peak_error_m", "peak_error_m", "peak_current_mA",
                        "phase_lag_s"}) {
    out.cell(h);
  }
  out.end_row();
  auto num = [](double v) { return std::isfinite(v) ? fmt::format("{:.10g}", v) : std::string(); };
  for (const auto& row : r.rows) {
    for (std::size_t j = 0; j < row.runs.size(); ++j) {
      const auto& m = row.runs[j].metrics;
      out.cell(row.effect.name).cell(r.controllers[j]).cell(m.completed ? "true" : "false");
      out.cell(num(m.steady_peak_error_m)).cell(num(m.peak_error_m)).cell(num(m.peak_current_mA));
      out.cell(num(m.phase_lag_s)).end_row();
    }
  }
  return out.take();
}

std::string json(const EffectsResult& r) {
  nlohmann::ordered_json j;
  j["scenario"] = r.scenario_file;
  j["controllers"] = r.controllers;
  j["units"] = {{"steady_peak_error_m", "m"}, {"peak_current_mA", "mA"}, {"phase_lag_s", "s"}};
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::ordered_json(v) : nlohmann::ordered_json(nullptr); };
  for (const auto& row : r.rows) {
    nlohmann::ordered_json e;
    e["effect"] = row.effect.name;
    e["what"] = row.effect.what;
    for (const auto& o : row.effect.overrides) e["overrides"].push_back(o.key + "=" + o.value);
    for (std::size_t k = 0; k < row.runs.size(); ++k) {
      const auto& m = row.runs[k].metrics;
      e["runs"].push_back({{"controller", r.controllers[k]},
                           {"completed", m.completed},
                           {"message", m.message},
                           {"steady_peak_error_m", num(m.steady_peak_error_m)},
                           {"peak_error_m", num(m.peak_error_m)},
                           {"peak_current_mA", num(m.peak_current_mA)},
                           {"phase_lag_s", num(m.phase_lag_s)}});
    }
    j["effects"].push_back(std::move(e));
  }
  return results::json_text(j);
}

}  // namespace

std::vector<results::OutputFile> effects_files(const EffectsResult& r) {
  return {{"effects.md", markdown(r)}, {"effects.csv", csv(r)}, {"effects.json", json(r)}};
}

}  // namespace ehs::studies

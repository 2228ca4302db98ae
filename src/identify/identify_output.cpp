// SPDX-License-Identifier: BSD-3-Clause
// What `ehs identify` writes (ehs/identify/identify.hpp; docs/identification.md): identified.toml
// with its [montecarlo] box, fit.json, fit.csv, the options' table and the validation's summary.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <nlohmann/json.hpp>

#include "ehs/identify/identify.hpp"
#include "ehs/identify/model_two_chamber.hpp"
#include "ehs/studies/design.hpp"

namespace ehs::identify {

namespace {

// Standard deviation of a linear combination sum_i w_i p_i of the fitted parameters.
double combo_std(const FitResult& f, const std::vector<std::pair<std::size_t, double>>& w) {
  double v = 0;
  for (const auto& [i, a] : w) {
    for (const auto& [j, b] : w) v += a * b * f.covariance[i][j];
  }
  return std::sqrt(std::max(v, 0.0));
}

}  // namespace

namespace {

// A [montecarlo] box of +-sigmas standard errors: the relative standard deviation of each
// uncertainty key (a combination of the log groups), and the load from its group.
struct BoxRow {
  const char* key;
  double sd;
};
std::string box_toml(const FitResult& f, std::span<const BoxRow> rows, std::size_t load_group, const char* what,
                     double sigmas) {
  std::string t = fmt::format(
      "\n[montecarlo]  # +-{:g} standard errors of the {} (docs/identification.md); the controller keeps the "
      "estimate\ndefault_relative = 0.0\n\n[montecarlo.ranges]\n",
      sigmas, what);
  for (const BoxRow& r : rows) {
    t += fmt::format("\"{}\" = {{ distribution = \"uniform\", relative = {} }}\n", r.key,
                     studies::exact(std::min(sigmas * r.sd, 0.9)));
  }
  const GroupEstimate& fl = f.groups[load_group];
  t += fmt::format("\"load.value_N\" = {{ distribution = \"uniform\", absolute = {}, center = {} }}\n",
                   studies::exact(sigmas * fl.std_error), studies::exact(fl.value));
  return t;
}

// The two-chamber fit's box: m (a3), k, b, beta_e (from c_A: the oil's modulus with chamber A's
// volume), Cil (C_i), kv (K) and the load.
std::string two_chamber_box_toml(const Identification& id, double sigmas) {
  using M = ModelTwoChamber;
  const FitResult& f = id.fit;
  const BoxRow rows[] = {
      {"uncertainty.m", combo_std(f, {{M::A3, -1.0}})},
      {"uncertainty.k", combo_std(f, {{M::A1, 1.0}, {M::A3, -1.0}})},
      {"uncertainty.b", combo_std(f, {{M::A2, 1.0}, {M::A3, -1.0}})},
      {"uncertainty.beta_e", combo_std(f, {{M::CA, 1.0}})},
      {"uncertainty.Cil", combo_std(f, {{M::CI, 1.0}})},
      {"uncertainty.kv", combo_std(f, {{M::KQ, 1.0}})},
  };
  return box_toml(f, rows, M::FL, "two-chamber identification", sigmas);
}

bool two_chamber(const Identification& id) { return id.fit_options.model == FitModel::TwoChamber; }

}  // namespace

std::string montecarlo_box_toml(const Identification& id, double sigmas) {
  if (two_chamber(id)) return two_chamber_box_toml(id, sigmas);
  using M = Model6;
  const FitResult& f = id.fit;
  // Log-parameters: log m = log A_p - log a3, log k = log a1 + log m, log b = log a2 + log m,
  // log beta_e = log h2 + const, log C_tl = log h3 - log h2 + const, log k_v = log b_u - log h2 + const.
  const BoxRow rows[] = {
      {"uncertainty.m", combo_std(f, {{M::A3, -1.0}})},
      {"uncertainty.k", combo_std(f, {{M::A1, 1.0}, {M::A3, -1.0}})},
      {"uncertainty.b", combo_std(f, {{M::A2, 1.0}, {M::A3, -1.0}})},
      {"uncertainty.beta_e", combo_std(f, {{M::H2, 1.0}})},
      {"uncertainty.Cil", combo_std(f, {{M::H3, 1.0}, {M::H2, -1.0}})},
      {"uncertainty.Cel", combo_std(f, {{M::H3, 1.0}, {M::H2, -1.0}})},
      {"uncertainty.kv", combo_std(f, {{M::BU, 1.0}, {M::H2, -1.0}})},
  };
  return box_toml(f, rows, M::FL, "identification", sigmas);
}

std::string identified_toml(const Identification& id, double sigmas) {
  if (two_chamber(id)) {
    return fmt::format(
               "# The axis identified by `ehs identify --model two_chamber` from {} (docs/identification.md):\n"
               "# [true_plant] is the two-chamber estimate (groups a1..C_i, F_L; A_A, alpha, P_s, the volumes' "
               "geometry,\n# the valve's laps and null leakage, the spool, air, hoses and the friction as in "
               "the\n# scenario given), [plant] its (6) equivalent, [montecarlo] spans +-{:g} standard "
               "errors.\n",
               id.log_origin, sigmas) +
           scenario::to_toml(id.identified) + montecarlo_box_toml(id, sigmas);
  }
  std::string head = fmt::format(
      "# The axis identified by `ehs identify` from {} (docs/identification.md): [plant] is the estimate\n"
      "# (groups a1..b_u and F_L of model (6); A_p, P_s, V_t, C_d, w, rho and the friction as in the "
      "scenario given),\n"
      "# the simulated plant is the estimate (no uncertainty), [montecarlo] spans +-{:g} standard errors.\n",
      id.log_origin, sigmas);
  return head + scenario::to_toml(id.identified) + montecarlo_box_toml(id, sigmas);
}

namespace {

using nlohmann::json;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// fit.json's "groups": every group's estimate beside its nominal value and start.
json groups_json(const Identification& id) {
  const FitResult& f = id.fit;
  json groups = json::array();
  std::vector<double> truth_nominal;
  if (two_chamber(id)) {
    const auto& s = id.scenario;
    const auto g = ModelTwoChamber::groups_of(s.plant, s.true_plant, s.friction, s.load.value_N);
    truth_nominal.assign(g.begin(), g.end());
  } else {
    const auto g = nominal_groups(id.scenario);
    truth_nominal.assign(g.begin(), g.end());
  }
  const GroupInfo* info = two_chamber(id) ? ModelTwoChamber::kInfo.data() : Model6::kInfo.data();
  for (std::size_t k = 0; k < f.groups.size(); ++k) {
    const GroupEstimate& g = f.groups[k];
    groups.push_back({{"name", g.name},
                      {"unit", g.unit},
                      {"meaning", g.meaning},
                      {"nominal", num(truth_nominal[k])},
                      {"start", num(g.start)},
                      {"estimate", num(g.value)},
                      {"std_error", num(g.std_error)},
                      {"relative_std_error", num(g.rel_std_error)},
                      {"ci95", {num(g.ci95_lo), num(g.ci95_hi)}},
                      {"parameter", g.fixed ? "given (nominal 0, not fitted)"
                                                    : (info[k].log_parameter ? "log" : "linear")},
                      {"information", num(g.param_std > 0 ? 1.0 / (g.param_std * g.param_std) : 0.0)}});
  }
  return groups;
}

// fit.json's "validation": the free runs on the held-out rows (null without them).
json validation_json(const Identification& id) {
  const Validation& v = id.fit.validation;
  if (v.rows == 0) return nullptr;
  json val{{"fraction", id.fit_options.validation_fraction},
           {"first_row", v.first_row},
           {"rows", v.rows},
           {"t_begin_s", num(v.t_begin_s)},
           {"t_end_s", num(v.t_end_s)},
           {"horizon_s", num(v.horizon_s)},
           {"windows", v.windows},
           {"method", "each window of horizon_s run free under the logged current from the state read off the "
                      "smoothed log; rows not used by the fit"},
           {"position_rms_um", num(v.position_rms_m * 1e6)},
           {"position_max_abs_um", num(v.position_max_abs_m * 1e6)},
           {"nominal_position_rms_um", num(v.nominal_position_rms_m * 1e6)},
           {"nominal_position_max_abs_um", num(v.nominal_position_max_abs_m * 1e6)}};
  if (!v.simulated_pressures_Pa.empty()) {  // the two-chamber fit: over p_A and p_B together
    const std::string what = two_chamber(id) ? "chamber_pressure" : "load_pressure";
    val[what + "_rms_kPa"] = num(v.pressure_rms_Pa * 1e-3);
    val[what + "_max_abs_kPa"] = num(v.pressure_max_abs_Pa * 1e-3);
  }
  return val;
}

json residual_json(const ResidualStats& s, const char* unit) {
  return json{{"samples", s.samples},
              {"rms", num(s.rms)},
              {"max_abs", num(s.max_abs)},
              {"noise_level", num(s.noise_level)},
              {"unit", unit}};
}

}  // namespace

std::string fit_json(const Identification& id, double sigmas) {
  const FitResult& f = id.fit;
  json j;
  j["log"] = id.log_origin;
  j["model"] = two_chamber(id) ? "two-chamber (F1)-(F8) with the spool, friction (33) and geometry given, a "
                                 "constant load"
                               : "eq. (6) with friction (33) given and a constant load";
  j["given"] = {{"Ap_m2", id.scenario.plant.Ap_m2},
                {"Ps_Pa", id.scenario.plant.Ps_Pa},
                {"friction", "scenario's [friction]"}};
  if (two_chamber(id)) {
    const auto k = ModelTwoChamber::known_of(id.scenario);
    j["given"]["area_ratio"] = k.area_ratio;
    j["given"]["V_A_m3"] = k.V_A_m3;
    j["given"]["V_B_m3"] = k.V_B_m3;
    j["given"]["null_flow_coefficient"] = k.null_flow_coefficient;
    j["given"]["transition_Pa"] = k.transition_Pa;
    j["given"]["spool"] = "scenario's actuator.spool (the logged current through it)";
  }
  j["start"] = f.start_source;
  j["groups"] = groups_json(id);
  json corr = json::array();
  for (const auto& row : f.correlation) {
    json r = json::array();
    for (double v : row) r.push_back(num(v));
    corr.push_back(r);
  }
  j["correlation"] = corr;
  j["residuals"] = {{"position", residual_json(f.position, "m")}};
  if (f.pressure.samples > 0)
    j["residuals"][two_chamber(id) ? "chamber_pressures" : "load_pressure"] = residual_json(f.pressure, "Pa");
  j["solver"] = {{"segments", f.segments},          {"rk4_substeps_per_sample", f.rk4_substeps},
                 {"iterations", f.iterations},      {"initial_cost", num(f.initial_cost)},
                 {"final_cost", num(f.final_cost)}, {"variance_factor", num(f.variance_factor)},
                 {"time_s", num(f.solve_time_s)},   {"termination", f.termination}};
  j["validation"] = validation_json(id);
  j["fit_rows"] = f.fit_rows;
  j["montecarlo_sigmas"] = sigmas;
  const auto& p = id.identified.plant;
  j["plant"] = {{"m", p.m_kg},
                {"k", p.k_N_per_m},
                {"b", p.b_Ns_per_m},
                {"beta_e", p.beta_e_Pa},
                {"Cil", p.Cil_m5_per_Ns},
                {"Cel", p.Cel_m5_per_Ns},
                {"kv", p.kv_m_per_mA},
                {"load_N", id.identified.load.value_N}};
  if (two_chamber(id)) {
    j["plant"]["Vt"] = p.Vt_m3;
    j["plant"]["dead_volume_B_m3"] = id.identified.true_plant.cylinder.dead_volume_B_m3;
    j["plant"]["hose_volume_B_m3"] = id.identified.true_plant.cylinder.hose_volume_B_m3;
  }
  return j.dump(2) + "\n";
}

std::string fit_csv(const Identification& id, const AxisLog& log) {
  // The identified model over each segment of the fit from the fit's own segment start state
  // (what the output error compared with the log), then the validation's free runs (validation = 1).
  const FitResult& f = id.fit;
  const Validation& v = f.validation;
  std::string out = "time_s,position_m,simulated_position_m";
  for (const std::string& c : f.pressure_columns) out += "," + c + ",simulated_" + c;
  out += ",validation\n";
  auto column = [&](const std::string& name) -> const std::vector<double>& {
    if (name == kLogPressureA) return log.pressure_A_Pa;
    if (name == kLogPressureB) return log.pressure_B_Pa;
    return log.load_pressure_Pa;
  };
  const std::size_t fitted = std::min(f.simulated_position_m.size(), log.size());
  for (std::size_t k = 0; k < fitted; ++k) {
    out += fmt::format("{:.10g},{:.10g},{:.10g}", log.t_s[k], log.position_m[k], f.simulated_position_m[k]);
    for (std::size_t c = 0; c < f.pressure_columns.size(); ++c)
      out += fmt::format(",{:.10g},{:.10g}", column(f.pressure_columns[c])[k], f.simulated_pressures_Pa[c][k]);
    out += ",0\n";
  }
  for (std::size_t i = 0; i < v.rows; ++i) {
    const std::size_t k = v.first_row + i;
    out += fmt::format("{:.10g},{:.10g},{:.10g}", log.t_s[k], log.position_m[k], v.simulated_position_m[i]);
    for (std::size_t c = 0; c < f.pressure_columns.size() && c < v.simulated_pressures_Pa.size(); ++c)
      out += fmt::format(",{:.10g},{:.10g}", column(f.pressure_columns[c])[k], v.simulated_pressures_Pa[c][i]);
    out += ",1\n";
  }
  return out;
}

namespace {
struct OptionRows {
  std::string out;
  static std::string flag(const param::Info& i) {
    std::string f = "--" + std::string(i.name);
    std::replace(f.begin(), f.end(), '_', '-');
    return f;
  }
  void row(const param::Info& i, const std::string& def, const std::string& rule) {
    out += fmt::format("| `{}` | `{}` | {} | {} | {} | {} |\n", flag(i), i.name, i.unit, def, rule, i.doc);
  }
  void number(double& x, const param::Info& i, const param::Range& r) { row(i, param::format_number(x), r.text()); }
  void integer(int& x, const param::Info& i, const param::Range& r) { row(i, std::to_string(x), r.text(true)); }
  void flag(bool& x, const param::Info& i) { row(i, x ? "true" : "false", "true or false"); }
  template <class E>
  void choice(E& x, const param::Info& i, const param::Choices<E>& c) {
    row(i, std::string("\"") + c.name_of(x) + "\"", c.text());
  }
};
}  // namespace

std::string fit_options_markdown() {
  OptionRows rows;
  rows.out = "| option | ehs.identify | unit | default | rule | meaning |\n|---|---|---|---|---|---|\n";
  FitOptions o;
  param::describe(o, rows);
  return rows.out;
}

std::string validation_summary(const Identification& id) {
  const Validation& v = id.fit.validation;
  if (v.rows == 0) return {};
  std::string t = fmt::format(
      "validation on the held-out {:.4g} s to {:.4g} s ({} rows, not fitted; {} free runs of {:.4g} s from the "
      "logged state): position error rms {:.3g} um, max {:.3g} um",
      v.t_begin_s, v.t_end_s, v.rows, v.windows, v.horizon_s, v.position_rms_m * 1e6, v.position_max_abs_m * 1e6);
  if (!v.simulated_pressures_Pa.empty())
    t += fmt::format("; pressure error rms {:.3g} kPa, max {:.3g} kPa", v.pressure_rms_Pa * 1e-3, v.pressure_max_abs_Pa * 1e-3);
  t += fmt::format(" (the nominal plant: rms {:.3g} um, max {:.3g} um)", v.nominal_position_rms_m * 1e6,
                   v.nominal_position_max_abs_m * 1e6);
  return t;
}

std::vector<results::OutputFile> identification_files(const Identification& id, const AxisLog& log,
                                                 double sigmas) {
  std::vector<results::OutputFile> files;
  files.emplace_back("identified.toml", identified_toml(id, sigmas));
  files.emplace_back("fit.json", fit_json(id, sigmas));
  files.emplace_back("fit.csv", fit_csv(id, log));
  return files;
}

}  // namespace ehs::identify

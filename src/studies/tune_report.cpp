// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/studies/tune_report.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "ehs/results/json_text.hpp"

#include "ehs/scenario/scenario.hpp"
#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/hgeso_controller.hpp"

namespace ehs::studies {

namespace {
/// Shortest round-trip text, always a TOML float (350 -> 350.0).
std::string num(double v) {
  std::string t = fmt::format("{}", v);
  if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
  return t;
}
/// A JSON number; a value that is not finite as a string ("inf", "-inf", "nan"; docs/outputs.md).
nlohmann::ordered_json jnum(double v) {
  if (std::isfinite(v)) return v;
  return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf");
}
std::string cplx(std::complex<double> z) { return fmt::format("{:.6g}{:+.6g}i", z.real(), z.imag()); }
}  // namespace

namespace {

/// Everything a tune report shows, computed once.
struct Design {
  model::PlantParams plant;
  double Ts = 1e-3, kappa = 0.5;
  analysis::SensitivityGains sg;
  rt::HgesoGains hg;
  analysis::ObserverConditions oc;
  std::array<double, 4> Lc{};
  double kd = 0.0, fastest = 0.0;
};

/// The plant, Ts and kappa: the file's (if any), then the request's where given.
void plant_and_sampling(const TuneRequest& q, Design& dz) {
  model::PlantParams& plant = dz.plant;
  double& Ts = dz.Ts;
  double& kappa = dz.kappa;
  if (!q.file.empty()) {
    const scenario::Scenario s = scenario::load_scenario(q.file);
    const rt::HgesoControllerParams p = scenario::proposed_controller_params(s);
    plant = p.model_plant();  // the controller's model (input_gain_factor applied)
    Ts = p.axis.sample_time_s;
    kappa = p.kappa;
  }
  // Given (not NaN): by the scenario's own rules for axis.sample_time_s and controller.kappa.
  if (!std::isnan(q.sample_time_s)) {
    Ts = q.sample_time_s;
    rt::HgesoControllerParams d;
    d.axis.sample_time_s = Ts;
    if (auto e = d.validate(); !e.empty()) throw scenario::ScenarioError("tune: --sample-time: " + e);
  }
  if (!std::isnan(q.kappa)) {
    kappa = q.kappa;
    rt::HgesoControllerParams d;
    d.kappa = kappa;
    if (auto e = d.validate(); !e.empty()) throw scenario::ScenarioError("tune: --kappa: " + e);
  }
}

/// Gains that overflow (--wn 1e308: w_n^2 = inf) are not a design: refused, naming the gain.
void check_finite(const TuneRequest& q, const Design& dz) {
  const auto& [plant, Ts, kappa, sg, hg, oc, Lc, kd, fastest] = dz;
  {
    const std::pair<const char*, double> gains[] = {
        {"k1", sg.k1_slow}, {"k2", sg.k2_fast}, {"k1 k2 = w_n^2", q.wn_rad_s * q.wn_rad_s},
        {"k1 + k2 = 2 zeta w_n", 2 * q.zeta * q.wn_rad_s}, {"observer Lc1", Lc[0]}, {"observer Lc2", Lc[1]},
        {"observer Lc3", Lc[2]}, {"observer Lc4", Lc[3]}, {"l1", hg.l[0]}, {"l2", hg.l[1]}, {"l3", hg.l[2]},
        {"l4", hg.l[3]}, {"lambda_max(P_eta)", oc.lambda_max_P}, {"gamma_A1", oc.gamma_A1}, {"gamma_phi", oc.gamma_phi}};
    for (const auto& [name, v] : gains) {
      if (!std::isfinite(v)) {
        throw scenario::ScenarioError(fmt::format("tune: --wn {} rad/s, --zeta {}, --observer-bandwidth {} rad/s, --epsilon {} "
                                            "give {} = {}: not finite (the settings are out of any useful range)",
                                            q.wn_rad_s, q.zeta, q.observer_bandwidth_rad_s, q.epsilon, name, v));
      }
    }
  }
}

Design design_of(const TuneRequest& q) {
  Design dz;
  plant_and_sampling(q, dz);
  const model::PlantParams& plant = dz.plant;
  const double Ts = dz.Ts, kappa = dz.kappa;
  analysis::SensitivityGains& sg = dz.sg;
  try {
    sg = analysis::sensitivity_gains(q.wn_rad_s, q.zeta);
  } catch (const std::invalid_argument& e) {
    throw scenario::ScenarioError(e.what());
  }
  rt::HgesoControllerParams p;
  p.plant = plant;
  p.gains.k1 = sg.k1_slow;
  p.gains.k2 = sg.k2_fast;
  p.gains.k3 = q.k3;
  p.gains.k4 = q.k4;
  p.gains.v = q.v;
  p.axis.sample_time_s = Ts;
  p.kappa = kappa;
  p.observer.bandwidth_rad_s = q.observer_bandwidth_rad_s;
  if (auto e = p.validate(); !e.empty()) throw scenario::ScenarioError("tune: " + e);
  dz.hg = rt::HgesoGains::from_bandwidth(q.observer_bandwidth_rad_s, q.epsilon);
  analysis::ObserverConditions& oc = dz.oc;
  try {
    oc = analysis::observer_conditions(plant, dz.hg, q.range);
  } catch (const std::invalid_argument& e) {
    throw scenario::ScenarioError(std::string("tune: ") + e.what());
  }
  rt::DiscreteHgesoParams dp;
  dp.bandwidth_rad_s = q.observer_bandwidth_rad_s;
  const rt::DiscreteHgeso dobs(model::derive_coefficients(plant), dp, Ts);
  const auto Lc = dobs.gains();
  std::copy(Lc.begin(), Lc.end(), dz.Lc.begin());
  dz.kd = p.kd_bound_rad_s();
  dz.fastest = std::max(sg.k2_fast, q.k3 + dz.kd);

  check_finite(q, dz);
  return dz;
}

std::string design_toml(const TuneRequest& q, const Design& dz) {
  const auto& [plant, Ts, kappa, sg, hg, oc, Lc, kd, fastest] = dz;
  std::string t;
  t += fmt::format("# ehs tune: Section III steps 1-6 with w_n = {} rad/s, zeta = {}\n", q.wn_rad_s, q.zeta);
  t += fmt::format("# (28): k1 k2 = w_n^2 = {:.6g}, k1 + k2 = 2 zeta w_n = {:.6g}. Two solutions: (k1, k2) = "
                   "({:.6g}, {:.6g}) or ({:.6g}, {:.6g}).\n",
                   q.wn_rad_s * q.wn_rad_s, 2 * q.zeta * q.wn_rad_s, sg.k1_slow, sg.k2_fast, sg.k1_alt, sg.k2_alt);
  t += "# Chosen: k1 <= k2, the inner e2 loop faster than the outer e1 loop (Table I: 300, 500).\n";
  t += fmt::format("# Step 6: k3 between the mechanical poles is enough with the nonlinear gain (13) (Table I: 350);"
                   " k4 and v small (1, 0.001).\n");
  t += fmt::format("# Sampled at Ts = {} s: k_d <= kappa / Ts - k3 = {:.6g} rad/s; fastest error pole {:.6g} rad/s "
                   "= {:.3g} rad per sample; observer / fastest pole = {:.3g} (keep >= 2; `ehs check` decides).\n",
                   Ts, kd, fastest, fastest * Ts, q.observer_bandwidth_rad_s / fastest);
  t += "[controller]\n";
  t += fmt::format("k1 = {}\nk2 = {}\nk3 = {}\nk4 = {}\nv = {}\nkappa = {}\n", num(sg.k1_slow), num(sg.k2_fast),
                   num(q.k3), num(q.k4), num(q.v), num(kappa));
  t += "\n[observer]\n";
  t += fmt::format("bandwidth_rad_s = {}\n", num(q.observer_bandwidth_rad_s));
  t += fmt::format("# sampled (discrete HGESO at Ts = {} s): Lc = [{}, {}, {}, {}], poles at exp(-omega_o Ts) = {:.6g}\n",
                   Ts, num(Lc[0]), num(Lc[1]), num(Lc[2]), num(Lc[3]), std::exp(-q.observer_bandwidth_rad_s * Ts));
  t += "# continuous HGESO (38) with the same poles (use instead of bandwidth_rad_s in sim.mode = \"continuous\"):\n";
  t += fmt::format("# l1 = {}\n# l2 = {}\n# l3 = {}\n# l4 = {}\n# epsilon = {}\n", num(hg.l[0]), num(hg.l[1]),
                   num(hg.l[2]), num(hg.l[3]), num(hg.epsilon));
  t += fmt::format("# Theorem 2: eig(A_eta) = {}, {}, {}, {}; lambda_max(P_eta) = {:.6g} ((51))\n", cplx(oc.eig_A_eta[0]),
                   cplx(oc.eig_A_eta[1]), cplx(oc.eig_A_eta[2]), cplx(oc.eig_A_eta[3]), oc.lambda_max_P);
  t += fmt::format("# gamma_A1 (45) = {:.6g}, gamma_phi (47)-(48) = {:.6g} over |u| <= {} mA, |P_L| <= {} P_s\n",
                   oc.gamma_A1, oc.gamma_phi, q.range.max_current_mA, q.range.max_load_pressure_fraction);
  t += fmt::format("# (49) with theta = 1/2: epsilon < {:.6g}: {} for epsilon = {} (largest epsilon with these l_i: {:.6g})\n",
                   oc.epsilon_bound, oc.satisfied ? "satisfied" : "NOT satisfied", q.epsilon, oc.epsilon_max);
  return t;
}

std::string design_json(const TuneRequest& q, const Design& dz) {
  const auto& [plant, Ts, kappa, sg, hg, oc, Lc, kd, fastest] = dz;
  using J = nlohmann::ordered_json;
  J P = J::array(), eig = J::array();
  for (std::size_t i = 0; i < 16; ++i) P.push_back(jnum(oc.P_eta[i]));
  for (const auto& z : oc.eig_A_eta) eig.push_back(J::array({jnum(z.real()), jnum(z.imag())}));
  const J j = {{"wn_rad_s", jnum(q.wn_rad_s)}, {"zeta", jnum(q.zeta)}, {"k1", jnum(sg.k1_slow)},
               {"k2", jnum(sg.k2_fast)}, {"k1_alt", jnum(sg.k1_alt)}, {"k2_alt", jnum(sg.k2_alt)},
               {"k3", jnum(q.k3)}, {"k4", jnum(q.k4)}, {"v", jnum(q.v)}, {"sample_time_s", jnum(Ts)},
               {"kappa", jnum(kappa)}, {"kd_bound_rad_s", jnum(kd)},
               {"observer_bandwidth_rad_s", jnum(q.observer_bandwidth_rad_s)},
               {"discrete_gains", {jnum(Lc[0]), jnum(Lc[1]), jnum(Lc[2]), jnum(Lc[3])}},
               {"l", {jnum(hg.l[0]), jnum(hg.l[1]), jnum(hg.l[2]), jnum(hg.l[3])}},
               {"epsilon", jnum(hg.epsilon)}, {"eig_A_eta", eig}, {"P_eta", P},
               {"lambda_max_P_eta", jnum(oc.lambda_max_P)}, {"gamma_A1", jnum(oc.gamma_A1)},
               {"gamma_phi", jnum(oc.gamma_phi)}, {"epsilon_bound", jnum(oc.epsilon_bound)},
               {"bound_satisfied", oc.satisfied}, {"epsilon_max", jnum(oc.epsilon_max)},
               {"operating_range", {{"max_current_mA", jnum(q.range.max_current_mA)},
                                    {"max_load_pressure_fraction", jnum(q.range.max_load_pressure_fraction)}}}};
  return results::json_text(j);
}

}  // namespace

TuneReport tune_report(const TuneRequest& q) {
  const Design dz = design_of(q);
  TuneReport rep;
  rep.toml = design_toml(q, dz);
  rep.json = design_json(q, dz);
  return rep;
}

}  // namespace ehs::studies

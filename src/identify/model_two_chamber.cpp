// SPDX-License-Identifier: BSD-3-Clause
// The two-chamber model of the fit (ehs/identify/model_two_chamber.hpp): what it takes from a
// scenario, the groups of a plant, the identified scenario, the starting states and the spool's
// output from the logged current.
#include "ehs/identify/model_two_chamber.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>

namespace ehs::identify {

namespace {

using M = ModelTwoChamber;

// (F2)'s edge gain per unit of the rated opening (as sim::TwoChamberPlant).
double edge_gain(const model::PlantParams& p, const sim::ServoValveParams& v) {
  return v.sizing == sim::ValveSizing::Datasheet ? v.rated_flow_m3_per_s / std::sqrt(v.rated_drop_Pa)
                                                 : p.Cd * p.w_m * p.kv_m_per_mA * v.rated_current_mA *
                                                       std::sqrt(2.0 / p.rho_kg_per_m3);
}

// Cross-piston leakage C_i = C_il + (1 - share) C_el / 2 (as sim::TwoChamberPlant).
double cross_leakage(const model::PlantParams& p, const sim::TruePlantSettings& tp) {
  return p.Cil_m5_per_Ns + (1.0 - tp.cylinder.external_leakage_share) * 0.5 * p.Cel_m5_per_Ns;
}

}  // namespace

M::Known M::known_of(const scenario::Scenario& s) {
  const auto& tp = s.true_plant;
  if (tp.model != sim::PlantModel::TwoChamber) {
    throw IdentifyError(
        "identify.model = two_chamber: needs the scenario's true_plant.model = \"two_chamber\" (its [true_plant] "
        "gives the cylinder's volumes and the valve's geometry; got \"load_pressure\")");
  }
  const auto& c = tp.cylinder;
  if (std::isnan(c.dead_volume_A_m3) || std::isnan(c.dead_volume_B_m3)) {
    throw IdentifyError(
        "identify.model = two_chamber: true_plant.cylinder.dead_volume_A_m3 and dead_volume_B_m3 must be given "
        "(the fit takes the chambers' volumes from the drawing; got NaN = derived)");
  }
  Known k;
  k.Ap_m2 = s.plant.Ap_m2;
  k.area_ratio = s.plant.area_ratio;
  k.Ps_Pa = s.plant.Ps_Pa;
  k.friction = s.friction;
  const double half = 0.5 * c.stroke_m;
  k.V_A_m3 = c.dead_volume_A_m3 + c.hose_volume_A_m3 + k.Ap_m2 * half;
  k.V_B_m3 = c.dead_volume_B_m3 + c.hose_volume_B_m3 + k.area_ratio * k.Ap_m2 * half;
  k.rated_current_mA = tp.valve.rated_current_mA;
  k.opening_limit = tp.valve.opening_limit;
  k.lap_PA = tp.valve.lap_PA;
  k.lap_BT = tp.valve.lap_BT;
  k.lap_PB = tp.valve.lap_PB;
  k.lap_AT = tp.valve.lap_AT;
  // K a_0 of sim::TwoChamberPlant: the null leakage at both ports at P_s / 2, whatever K.
  k.null_flow_coefficient = tp.valve.null_leakage_m3_per_s / (2.0 * std::sqrt(0.5 * k.Ps_Pa));
  k.transition_Pa = std::max(tp.valve.transition_Pa, 1e3);
  k.Ce_m5_per_Ns = c.external_leakage_share * s.plant.Cel_m5_per_Ns;
  k.spool = s.actuator.spool;
  k.hose_A_m3 = c.hose_volume_A_m3;
  k.hose_B_m3 = c.hose_volume_B_m3;
  k.air_fraction = tp.fluid.air_fraction;
  k.atmospheric_Pa = tp.fluid.atmospheric_Pa;
  k.inv_beta_hose = std::isfinite(tp.fluid.beta_hose_Pa) ? 1.0 / tp.fluid.beta_hose_Pa : 0.0;
  k.inv_beta_wall = std::isfinite(tp.fluid.beta_wall_Pa) ? 1.0 / tp.fluid.beta_wall_Pa : 0.0;
  return k;
}

std::array<double, M::kGroups> M::groups_of(const model::PlantParams& p, const sim::TruePlantSettings& tp,
                                             const sim::FrictionParams&, double load_N) {
  const auto& c = tp.cylinder;
  const double half = 0.5 * c.stroke_m, AA = p.Ap_m2, AB = p.area_ratio * p.Ap_m2;
  std::array<double, kGroups> g{};
  g[A1] = p.k_N_per_m / p.m_kg;
  g[A2] = p.b_Ns_per_m / p.m_kg;
  g[A3] = AA / p.m_kg;
  g[CA] = p.beta_e_Pa / (c.dead_volume_A_m3 + c.hose_volume_A_m3 + AA * half);
  g[CB] = p.beta_e_Pa / (c.dead_volume_B_m3 + c.hose_volume_B_m3 + AB * half);
  g[KQ] = edge_gain(p, tp.valve);
  g[CI] = cross_leakage(p, tp);
  g[FL] = load_N;
  return g;
}

scenario::Scenario M::scenario_of(const std::array<double, kGroups>& g, const scenario::Scenario& base) {
  const Known kn = known_of(base);
  scenario::Scenario s = base;
  model::PlantParams& p = s.plant;
  sim::TruePlantSettings& tp = s.true_plant;
  const double AA = p.Ap_m2, AB = p.area_ratio * p.Ap_m2, half = 0.5 * tp.cylinder.stroke_m;
  p.m_kg = AA / g[A3];
  p.k_N_per_m = g[A1] * p.m_kg;
  p.b_Ns_per_m = g[A2] * p.m_kg;
  // The oil's modulus from c_A and chamber A's volume; air, hoses and walls as given.
  const double beta = g[CA] * kn.V_A_m3;
  p.beta_e_Pa = beta;
  // Chamber B's volume beta / c_B: its dead volume (then its hose) takes the difference.
  auto& c = tp.cylinder;
  c.dead_volume_B_m3 = beta / g[CB] - c.hose_volume_B_m3 - AB * half;
  if (c.dead_volume_B_m3 < 0.0) {
    c.hose_volume_B_m3 += c.dead_volume_B_m3;
    c.dead_volume_B_m3 = 0.0;
  }
  if (c.hose_volume_B_m3 < 0.0) {
    throw IdentifyError(fmt::format(
        "identify: the estimate c_B = {:.4g} Pa/m^3 needs chamber B's mid-stroke volume {:.4g} m^3, less than its "
        "swept half {:.4g} m^3: not a plant the simulator can take",
        g[CB], beta / g[CB], AB * half));
  }
  p.Vt_m3 = 4.0 * beta / (g[CA] + p.area_ratio * p.area_ratio * g[CB]);  // the controller's (6)
  // The valve in the paper's sizing (so that uncertainty.kv scales it); its null leakage as given.
  tp.valve.sizing = sim::ValveSizing::Paper;
  p.kv_m_per_mA = g[KQ] / (p.Cd * p.w_m * tp.valve.rated_current_mA * std::sqrt(2.0 / p.rho_kg_per_m3));
  const double share = c.external_leakage_share;
  p.Cil_m5_per_Ns = g[CI] - (1.0 - share) * 0.5 * p.Cel_m5_per_Ns;
  if (p.Cil_m5_per_Ns < 0.0) {
    p.Cel_m5_per_Ns = 0.0;
    p.Cil_m5_per_Ns = g[CI];
  }
  s.uncertainty = sim::Uncertainty{};
  s.load.kind = sim::LoadKind::Constant;
  s.load.value_N = g[FL];
  return s;
}

std::array<double, M::kStates> M::state_from_log(const Known& k, const std::array<double, kGroups>& g, double x,
                                                  double v, double a, const double* p) {
  double pA, pB;
  if (p != nullptr) {
    pA = p[0];
    pB = p[1];
  } else {  // the force balance's P_L, split as at rest (sim::TwoChamberPlant::at_rest)
    const double pl = (a + g[A1] * x + g[A2] * v) / g[A3] + (g[FL] + sim::friction_force_N(k.friction, v)) / k.Ap_m2;
    const double a3 = k.area_ratio * k.area_ratio * k.area_ratio;
    pA = (pl + a3 * k.Ps_Pa) / (1.0 + a3);
    pB = k.area_ratio * k.area_ratio * (k.Ps_Pa - pA);
  }
  return {x, v, std::clamp(pA, -0.04 * k.Ps_Pa, 1.04 * k.Ps_Pa), std::clamp(pB, -0.04 * k.Ps_Pa, 1.04 * k.Ps_Pa)};
}

std::vector<double> spool_current_mA(const AxisLog& log, const sim::SpoolParams& sp, std::vector<double>* rate) {
  if (rate != nullptr) rate->clear();
  if (sp.order == 0 || log.size() < 2) return log.current_mA;
  if (rate != nullptr && sp.order == 2) rate->assign(log.size(), 0.0);
  const double w = 2.0 * std::numbers::pi * sp.bandwidth_Hz;
  const std::size_t n = log.size();
  std::vector<double> out(n, 0.0);
  double s[2] = {0.0, 0.0};  // (i, di/dt) at rest
  for (std::size_t k = 0; k + 1 < n; ++k) {
    out[k] = s[0];
    if (rate != nullptr && !rate->empty()) (*rate)[k] = s[1];
    const double dt = log.t_s[k + 1] - log.t_s[k], u = log.current_mA[k];
    const int m = std::max(1, static_cast<int>(std::ceil(dt * w / 0.1)));
    const double h = dt / m;
    for (int j = 0; j < m; ++j) {
      double k1[2], k2[2], k3[2], k4[2], t[2];
      sim::spool_derivative(sp, w, s, u, k1);
      for (int i = 0; i < 2; ++i) t[i] = s[i] + 0.5 * h * k1[i];
      sim::spool_derivative(sp, w, t, u, k2);
      for (int i = 0; i < 2; ++i) t[i] = s[i] + 0.5 * h * k2[i];
      sim::spool_derivative(sp, w, t, u, k3);
      for (int i = 0; i < 2; ++i) t[i] = s[i] + h * k3[i];
      sim::spool_derivative(sp, w, t, u, k4);
      for (int i = 0; i < 2; ++i) s[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
  }
  out[n - 1] = s[0];
  if (rate != nullptr && !rate->empty()) (*rate)[n - 1] = s[1];
  return out;
}

}  // namespace ehs::identify

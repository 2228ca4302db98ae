// SPDX-License-Identifier: BSD-3-Clause
// The groups <-> physical parameters of Model6, the fit's option rules and the Savitzky-Golay
// filter of the equation error and the segments' starting states (ehs/identify/fit.hpp).
#include "ehs/identify/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace ehs::identify {

// ---- Model6: groups <-> physical parameters

std::array<double, Model6::kGroups> Model6::groups_of(const model::PlantParams& p, double load_N) {
  const model::Coefficients c = model::derive_coefficients(p);
  return {c.a1, c.a2, c.a3, c.h2, c.h3, c.bu, load_N};
}

model::PlantParams Model6::plant_of(const std::array<double, kGroups>& g, const model::PlantParams& base) {
  model::PlantParams p = base;
  p.m_kg = base.Ap_m2 / g[A3];
  p.k_N_per_m = g[A1] * p.m_kg;
  p.b_Ns_per_m = g[A2] * p.m_kg;
  p.beta_e_Pa = g[H2] * base.Vt_m3 / (4.0 * base.Ap_m2);  // h2 = 4 beta_e A_p / V_t
  const double ctl = g[H3] * base.Ap_m2 / g[H2];          // h3 / h2 = C_tl / A_p
  const double ctl_base = base.Cil_m5_per_Ns + 0.5 * base.Cel_m5_per_Ns;
  if (ctl_base > 0.0) {
    p.Cil_m5_per_Ns = base.Cil_m5_per_Ns * ctl / ctl_base;
    p.Cel_m5_per_Ns = base.Cel_m5_per_Ns * ctl / ctl_base;
  } else {
    p.Cil_m5_per_Ns = ctl;
    p.Cel_m5_per_Ns = 0.0;
  }
  // b_u = 4 beta_e C_d w k_v / (V_t sqrt(rho)), times sqrt(2 / (1 + alpha^3)) for a single rod
  // (model::derive_coefficients, docs/fidelity.md "Single rod").
  const double a = base.area_ratio;
  const double rod = a == 1.0 ? 1.0 : std::sqrt(2.0 / (1.0 + a * a * a));
  p.kv_m_per_mA =
      g[BU] * base.Vt_m3 * std::sqrt(base.rho_kg_per_m3) / (4.0 * p.beta_e_Pa * base.Cd * base.w_m * rod);
  return p;
}

std::array<double, Model6::kStates> Model6::state_from_log(const Known& known, const std::array<double, kGroups>& g,
                                                          double x, double v, double a, const double* p) {
  double pl;
  if (p != nullptr) {
    pl = p[0];
  } else {
    const double ff = sim::friction_force_N(known.friction, v);
    pl = (a + g[A1] * x + g[A2] * v) / g[A3] + (g[FL] + ff) / known.Ap_m2;
  }
  return {x, v, std::clamp(pl, -0.95 * known.Ps_Pa, 0.95 * known.Ps_Pa)};
}

std::string FitOptions::validate() const { return param::check(*this, "identify."); }

// ---- Savitzky-Golay

std::array<std::vector<double>, 3> savitzky_golay(const std::vector<double>& y, double dt_s, int half_width) {
  const std::size_t n = y.size();
  const int M = half_width;
  const int W = 2 * M + 1;
  std::array<std::vector<double>, 3> d{std::vector<double>(n, 0.0), std::vector<double>(n, 0.0),
                                       std::vector<double>(n, 0.0)};
  if (n < static_cast<std::size_t>(W)) {
    d[0] = y;
    return d;
  }
  Eigen::MatrixXd V(W, 4);
  for (int i = 0; i < W; ++i) {
    const double tau = i - M;
    V(i, 0) = 1;
    V(i, 1) = tau;
    V(i, 2) = tau * tau;
    V(i, 3) = tau * tau * tau;
  }
  const Eigen::MatrixXd P = (V.transpose() * V).ldlt().solve(V.transpose());  // 4 x W
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t w0 = std::min(i >= static_cast<std::size_t>(M) ? i - M : 0, n - W);
    const double tau = static_cast<double>(i) - static_cast<double>(w0 + M);
    Eigen::Vector4d c = P * Eigen::Map<const Eigen::VectorXd>(y.data() + w0, W);
    d[0][i] = c[0] + tau * (c[1] + tau * (c[2] + tau * c[3]));
    d[1][i] = (c[1] + tau * (2 * c[2] + 3 * tau * c[3])) / dt_s;
    d[2][i] = (2 * c[2] + 6 * tau * c[3]) / (dt_s * dt_s);
  }
  return d;
}

}  // namespace ehs::identify

// SPDX-License-Identifier: BSD-3-Clause
// Step 1 of the fit (ehs/identify/fit.hpp; docs/identification.md): the equation error's starting
// values of the groups from the force balance (5) and the integrated continuity equation (6).
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "ehs/identify/fit.hpp"
#include "output_error.hpp"

namespace ehs::identify {

namespace {

double friction_N(const sim::FrictionParams& f, double v) { return sim::friction_force_N(f, v); }

bool plausible(double v, double nominal) {
  return std::isfinite(v) && v > nominal / 4.0 && v < nominal * 4.0;
}

}  // namespace

bool equation_error_start(const AxisLog& log, const Model6::Known& known,
                          const std::array<double, Model6::kGroups>& nominal, int half_width,
                          std::array<double, Model6::kGroups>& out, std::string& why) {
  using M6 = Model6;
  if (!log.has_pressure()) {
    why = "no load-pressure column: the equation error needs P_L";
    return false;
  }
  const double dt = detail::mean_dt(log);
  const auto x = savitzky_golay(log.position_m, dt, half_width);
  const auto p = savitzky_golay(log.load_pressure_Pa, dt, half_width);
  const std::size_t n = log.size();
  // Force balance (5): A_p P_L - F_F(v) = m a + k x + b v + F_L.
  Eigen::MatrixXd A(n, 4);
  Eigen::VectorXd rhs(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double v = x[1][i], a = x[2][i], pl = p[0][i];
    A.row(static_cast<Eigen::Index>(i)) << a, x[0][i], v, 1.0;
    rhs[static_cast<Eigen::Index>(i)] = known.Ap_m2 * pl - friction_N(known.friction, v);
  }
  // Continuity (6), dP_L/dt = -h2 v - h3 P_L + b_u sqrt(P_s - sgn(u) P_L) u, integrated from the
  // first sample: P_L - P_L,0 = -h2 (x - x_0) - h3 C_p + b_u C_u with the running integrals C_p of
  // P_L and C_u of sqrt(P_s - sgn(u) P_L) u (no derivative of the quantised position). Every term
  // then goes through the same Savitzky-Golay smoothing (linear: the equation still holds), which
  // takes out the quantisation error of x that h2 multiplies, and the equation is differenced over
  // windows of W samples so that no error accumulates over the whole log.
  std::vector<double> cp(n, 0.0), cu(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) {
    const double dt_k = log.t_s[k] - log.t_s[k - 1];
    const double u = log.current_mA[k - 1], pl = log.load_pressure_Pa[k - 1];
    const double sg = u > 0 ? 1.0 : (u < 0 ? -1.0 : 0.0);
    cp[k] = cp[k - 1] + 0.5 * (log.load_pressure_Pa[k - 1] + log.load_pressure_Pa[k]) * dt_k;
    cu[k] = cu[k - 1] + std::sqrt(std::max(Model6::valve_drop(known, sg, pl), 0.0)) * u * dt_k;
  }
  const std::vector<double> xs = x[0], ps = p[0], cps = savitzky_golay(cp, dt, half_width)[0],
                            cus = savitzky_golay(cu, dt, half_width)[0];
  const std::size_t W = 50;
  Eigen::MatrixXd B(n, 3);
  Eigen::VectorXd rhs2(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t j = k - k % W;
    B.row(static_cast<Eigen::Index>(k)) << -(xs[k] - xs[j]), -(cps[k] - cps[j]), cus[k] - cus[j];
    rhs2[static_cast<Eigen::Index>(k)] = ps[k] - ps[j];
  }
  const Eigen::Vector4d mech = A.colPivHouseholderQr().solve(rhs);
  const Eigen::Vector3d hyd = B.colPivHouseholderQr().solve(rhs2);
  const double m = mech[0];
  std::array<double, M6::kGroups> g{};
  g[M6::A1] = mech[1] / m;
  g[M6::A2] = mech[2] / m;
  g[M6::A3] = known.Ap_m2 / m;
  g[M6::H2] = hyd[0];
  g[M6::H3] = hyd[1];
  g[M6::BU] = hyd[2];
  g[M6::FL] = mech[3];
  out = nominal;
  std::string refused;
  for (std::size_t k = 0; k < M6::kGroups; ++k) {
    if (!M6::kInfo[k].log_parameter) {
      if (std::isfinite(g[k]) && std::abs(g[k]) < known.Ap_m2 * known.Ps_Pa) out[k] = g[k];
      continue;
    }
    if (plausible(g[k], nominal[k])) {
      out[k] = g[k];
    } else {
      refused += fmt::format("{}{} = {:.4g}", refused.empty() ? "" : ", ", M6::kInfo[k].name, g[k]);
    }
  }
  why = refused.empty() ? "" : "implausible equation-error values kept at nominal: " + refused;
  return true;
}

}  // namespace ehs::identify

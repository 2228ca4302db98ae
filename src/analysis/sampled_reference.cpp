// SPDX-License-Identifier: BSD-3-Clause
#include "sampled_reference.hpp"

#include <cmath>

namespace ehs::analysis::detail {

sim::TraceRow reference_row(const sim::TruePlant& plant, const model::PlantParams& tp, const sim::FrictionParams& f,
                            const sim::LoadParams& l, const rt::Reference& ref, const model::Coefficients& nominal,
                            double t, double t_u) {
  auto state = [&](double tt, double& x3dot) {
    const rt::ReferenceSample r = ref.at(tt);
    const double x3 = (tp.m_kg * r.rdd + tp.k_N_per_m * r.r + tp.b_Ns_per_m * r.rd + sim::load_force_N(l, tt) +
                       sim::friction_force_N(f, r.rd)) / tp.Ap_m2;
    x3dot = (tp.m_kg * r.rddd + tp.k_N_per_m * r.rd + tp.b_Ns_per_m * r.rdd + sim::load_force_rate_N_per_s(l, tt) +
             sim::friction_slope_Ns_per_m(f, r.rd) * r.rdd) / tp.Ap_m2;
    return sim::PlantState{r.r, r.rd, x3};
  };
  auto current = [&](const sim::PlantState& x, double x3dot) {
    const model::Coefficients& c = plant.coefficients();
    const double q = x3dot + c.h2 * x[1] + c.h3 * x[2];
    const double drop = model::valve_drop_Pa(c, model::sgn(q), x[2]);
    return q / (c.bu * std::sqrt(drop > 0.0 ? drop : 0.0) + 1e-300);
  };
  double x3dot = 0.0;
  const sim::PlantState x = state(t, x3dot);
  double x3dot_u = 0.0;
  const double u = current(state(t_u, x3dot_u), x3dot_u);  // the held command: its mid-interval value
  const auto z = plant.normal_form(x, current(x, x3dot), t, nominal);
  sim::TraceRow row;
  row.t = t;
  row.x1d = x[0];
  row.x1 = x[0];
  row.x2 = x[1];
  row.x3 = x[2];
  row.u = u;
  row.z1 = row.z1_hat = z[0];
  row.z2 = row.z2_hat = z[1];
  row.z3 = row.z3_hat = z[2];
  row.z4 = row.z4_hat = z[3];
  row.y = x[0];
  return row;
}

}  // namespace ehs::analysis::detail

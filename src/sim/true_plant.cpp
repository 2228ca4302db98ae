// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/sim/true_plant.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ehs::sim {

double friction_slope_Ns_per_m(const FrictionParams& f, double v) noexcept {
  const double s = f.tanh_slope_s_per_m;
  const double q = v / f.cs_m_per_s;
  const double ex = std::exp(-q * q);
  const double th = std::tanh(s * v);
  const double bracket = f.fc_N + (f.fs_N - f.fc_N) * ex;
  const double dbracket = (f.fs_N - f.fc_N) * ex * (-2.0 * q / f.cs_m_per_s);
  return f.fv_Ns_per_m + s * (1.0 - th * th) * bracket + th * dbracket;
}

double load_force_rate_N_per_s(const LoadParams& l, double t) noexcept {
  if (l.kind != LoadKind::Sine) return 0.0;
  const double w = 2.0 * std::numbers::pi * l.frequency_Hz;
  return l.amplitude_N * w * std::cos(w * t);
}

model::PlantParams Uncertainty::apply(const model::PlantParams& nominal) const noexcept {
  model::PlantParams out = nominal;
  // Pairs each nominal field with its deviation: both structs are described in the same order.
  std::array<double, 16> r{};
  std::size_t n = 0;
  param::for_each_number(const_cast<model::PlantParams&>(rel), [&](const param::Info&, double& x) { r[n++] = x; });
  n = 0;
  param::for_each_number(out, [&](const param::Info&, double& x) { x *= 1.0 + r[n++]; });
  return out;
}

Uncertainty paper_uncertainty_pattern() noexcept {
  Uncertainty u;
  u.rel.m_kg = 0.2;
  u.rel.k_N_per_m = -0.2;
  u.rel.b_Ns_per_m = -0.2;
  u.rel.beta_e_Pa = -0.2;
  u.rel.Vt_m3 = 0.2;
  u.rel.Cd = -0.2;
  u.rel.w_m = -0.2;
  return u;
}

TruePlant::TruePlant(const model::PlantParams& p, const FrictionParams& f, const LoadParams& l)
    : c_(model::derive_coefficients(p)), f_(f), l_(l) {
  if (auto e = p.validate("plant."); !e.empty()) throw std::invalid_argument(e);
  if (auto e = f.validate("friction."); !e.empty()) throw std::invalid_argument(e);
  if (auto e = l.validate("load."); !e.empty()) throw std::invalid_argument(e);
}

std::array<double, 4> TruePlant::normal_form(const PlantState& x, double u, double t,
                                             const model::Coefficients& n) const noexcept {
  const PlantState dx = derivative(x, u, t);
  // d/dt of (5): the jerk of the piston.
  const double jerk = -c_.a1 * x[1] - c_.a2 * dx[1] + c_.a3 * dx[2] -
                      c_.inv_m * (load_force_rate_N_per_s(l_, t) + friction_slope_Ns_per_m(f_, x[1]) * dx[1]);
  const double z1 = x[0], z2 = x[1], z3 = dx[1];
  const double d = jerk - model::alpha(n, z1, z2, z3) - model::beta(n, z1, z2, z3, model::sgn(u)) * u;
  return {z1, z2, z3, d};
}

}  // namespace ehs::sim

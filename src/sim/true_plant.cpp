#include "ehs/sim/true_plant.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>

namespace ehs::sim {

std::string FrictionParams::validate() const {
  auto nonneg = [](double v) { return std::isfinite(v) && v >= 0.0; };
  if (!nonneg(fv_Ns_per_m)) return "friction.fv: must be finite and >= 0";
  if (!nonneg(fc_N)) return "friction.fc: must be finite and >= 0";
  if (!nonneg(fs_N)) return "friction.fs: must be finite and >= 0";
  if (!std::isfinite(cs_m_per_s) || cs_m_per_s <= 0.0) return "friction.cs: must be finite and > 0";
  if (!nonneg(tanh_slope_s_per_m)) return "friction.tanh_slope: must be finite and >= 0";
  return {};
}

double friction_force_N(const FrictionParams& f, double v) noexcept {
  const double q = v / f.cs_m_per_s;
  return f.fv_Ns_per_m * v + std::tanh(f.tanh_slope_s_per_m * v) * (f.fc_N + (f.fs_N - f.fc_N) * std::exp(-q * q));
}

double friction_slope_Ns_per_m(const FrictionParams& f, double v) noexcept {
  const double s = f.tanh_slope_s_per_m;
  const double q = v / f.cs_m_per_s;
  const double ex = std::exp(-q * q);
  const double th = std::tanh(s * v);
  const double bracket = f.fc_N + (f.fs_N - f.fc_N) * ex;
  const double dbracket = (f.fs_N - f.fc_N) * ex * (-2.0 * q / f.cs_m_per_s);
  return f.fv_Ns_per_m + s * (1.0 - th * th) * bracket + th * dbracket;
}

std::string LoadParams::validate() const {
  if (!std::isfinite(value_N)) return "load.value_N: must be finite";
  if (!std::isfinite(step_time_s) || step_time_s < 0.0) return "load.step_time_s: must be finite and >= 0";
  if (!std::isfinite(amplitude_N)) return "load.amplitude_N: must be finite";
  if (!std::isfinite(frequency_Hz) || frequency_Hz < 0.0) return "load.frequency_Hz: must be finite and >= 0";
  return {};
}

double load_force_N(const LoadParams& l, double t) noexcept {
  switch (l.kind) {
    case LoadKind::Constant: return l.value_N;
    case LoadKind::Step: return t >= l.step_time_s ? l.value_N : 0.0;
    case LoadKind::Sine: return l.value_N + l.amplitude_N * std::sin(2.0 * std::numbers::pi * l.frequency_Hz * t);
  }
  return 0.0;
}

double load_force_rate_N_per_s(const LoadParams& l, double t) noexcept {
  if (l.kind != LoadKind::Sine) return 0.0;
  const double w = 2.0 * std::numbers::pi * l.frequency_Hz;
  return l.amplitude_N * w * std::cos(w * t);
}

std::string Uncertainty::validate() const {
  for (const auto& f : model::kPlantFields) {
    const double v = rel.*f.member;
    if (!std::isfinite(v) || v <= -1.0) {
      return std::string("uncertainty.") + f.key + ": relative deviation must be finite and > -1";
    }
  }
  return {};
}

model::PlantParams Uncertainty::apply(const model::PlantParams& nominal) const noexcept {
  model::PlantParams out = nominal;
  for (const auto& f : model::kPlantFields) out.*f.member *= 1.0 + rel.*f.member;
  return out;
}

Uncertainty notes_item5_uncertainty() noexcept {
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
  if (auto e = p.validate(); !e.empty()) throw std::invalid_argument(e);
  if (auto e = f.validate(); !e.empty()) throw std::invalid_argument(e);
  if (auto e = l.validate(); !e.empty()) throw std::invalid_argument(e);
}

PlantState TruePlant::derivative(const PlantState& x, double u, double t) const noexcept {
  const double drop = c_.Ps - model::sgn(u) * x[2];
  const double acc = -c_.a1 * x[0] - c_.a2 * x[1] + c_.a3 * x[2] -
                     c_.inv_m * (load_force_N(l_, t) + friction_force_N(f_, x[1]));  // (5)
  const double dp = -c_.h2 * x[1] - c_.h3 * x[2] + c_.bu * std::sqrt(drop > 0.0 ? drop : 0.0) * u;  // (6)
  return {x[1], acc, dp};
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

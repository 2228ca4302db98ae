// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/sim/two_chamber.hpp"

#include <cmath>
#include <stdexcept>

#include "ehs/model/normal_form.hpp"

namespace ehs::sim {

std::string FluidParams::validate(std::string_view prefix) const {
  if (auto e = param::check(*this, prefix); !e.empty()) return e;
  if (!(cavitation_Pa > -atmospheric_Pa)) {
    return param::join(prefix, "cavitation_Pa") + ": must be > -" + param::join(prefix, "atmospheric_Pa") +
           " (an absolute pressure above 0) (got " + param::format_number(cavitation_Pa) + " <= -" +
           param::format_number(atmospheric_Pa) + ")";
  }
  return {};
}

std::string TruePlantSettings::validate(std::string_view prefix) const {
  if (auto e = param::check(*this, prefix); !e.empty()) return e;
  return fluid.validate(param::join(prefix, "fluid."));
}

namespace {

// Equal dead volumes V0 with 1/(V0 + A_A L/2) + alpha^2/(V0 + A_B L/2) = 4/V_t: the hydraulic
// stiffness of (6) with the equivalent volume V_t at mid-stroke (V0 = V_t/2 - A_p L/2 for a double
// rod). The left side falls with V0: bisection. NaN if V_t is too small for the stroke.
double derived_dead_volume(double Vt, double AA, double AB, double alpha, double half_L) {
  const double a = AA * half_L, b = AB * half_L, target = 4.0 / Vt;
  auto f = [&](double V0) { return 1.0 / (V0 + a) + alpha * alpha / (V0 + b) - target; };
  if (alpha == 1.0) return 0.5 * Vt - a;  // closed form; exact for the paper's limit
  if (f(0.0) < 0.0) return std::nan("");
  double lo = 0.0, hi = Vt;
  while (f(hi) > 0.0) hi *= 2.0;
  for (int i = 0; i < 200 && hi - lo > 1e-16 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(mid) > 0.0 ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

TwoChamberPlant::TwoChamberPlant(const model::PlantParams& p, const FrictionParams& friction, const LoadParams& load,
                                 const TruePlantSettings& s)
    : m_(p.m_kg),
      k_(p.k_N_per_m),
      b_(p.b_Ns_per_m),
      AA_(p.Ap_m2),
      AB_(p.area_ratio * p.Ap_m2),
      alpha_(p.area_ratio),
      Ci_(p.Cil_m5_per_Ns + (1.0 - s.cylinder.external_leakage_share) * 0.5 * p.Cel_m5_per_Ns),
      Ce_(s.cylinder.external_leakage_share * p.Cel_m5_per_Ns),
      Ps_(p.Ps_Pa),
      beta_oil_(p.beta_e_Pa),
      half_L_(0.5 * s.cylinder.stroke_m),
      f_(friction),
      l_(load),
      fluid_(s.fluid),
      stop_(s.end_stops),
      valve_(s.valve),
      frozen_(s.cylinder.volumes == ChamberVolumes::MidStroke) {
  if (auto e = p.validate("plant."); !e.empty()) throw std::invalid_argument(e);
  if (auto e = friction.validate("friction."); !e.empty()) throw std::invalid_argument(e);
  if (auto e = load.validate("load."); !e.empty()) throw std::invalid_argument(e);
  if (auto e = s.validate("true_plant."); !e.empty()) throw std::invalid_argument(e);
  const double V0 = derived_dead_volume(p.Vt_m3, AA_, AB_, alpha_, half_L_);
  VA0_ = std::isnan(s.cylinder.dead_volume_A_m3) ? V0 : s.cylinder.dead_volume_A_m3;
  VB0_ = std::isnan(s.cylinder.dead_volume_B_m3) ? V0 : s.cylinder.dead_volume_B_m3;
  // Frozen volumes (the limit of (6)) need only positive mid-stroke volumes.
  const bool ok = frozen_ ? VA0_ + AA_ * half_L_ > 0.0 && VB0_ + AB_ * half_L_ > 0.0 : VA0_ >= 0.0 && VB0_ >= 0.0;
  if (!ok) {
    throw std::invalid_argument(
        "true_plant.cylinder.dead_volume_A_m3: derived from plant.Vt = " + param::format_number(p.Vt_m3) +
        " m^3, it is negative: Vt is smaller than the swept volume of true_plant.cylinder.stroke_m = " +
        param::format_number(s.cylinder.stroke_m) + " m (give the dead volumes, or a larger Vt or a shorter stroke)");
  }
  VhA_ = s.cylinder.hose_volume_A_m3;
  VhB_ = s.cylinder.hose_volume_B_m3;
  i_N_ = s.valve.rated_current_mA;
  s_max_ = s.valve.opening_limit;
  // (F2)'s edge gain per unit of the rated opening.
  K_ = s.valve.sizing == ValveSizing::Datasheet
           ? s.valve.rated_flow_m3_per_s / std::sqrt(s.valve.rated_drop_Pa)
           : p.Cd * p.w_m * p.kv_m_per_mA * i_N_ * std::sqrt(2.0 / p.rho_kg_per_m3);
  // Null leakage: a constant opening a_0 on every edge; at null with both ports at P_s / 2 the
  // supply flow is 2 K a_0 sqrt(P_s / 2) (the laminar transition aside).
  a0_ = s.valve.null_leakage_m3_per_s > 0.0 ? s.valve.null_leakage_m3_per_s / (2.0 * K_ * std::sqrt(0.5 * Ps_)) : 0.0;
  if (!std::isfinite(K_) || !(K_ > 0.0)) throw std::invalid_argument("true_plant.valve: the edge flow gain is not finite and > 0");
}

std::string two_chamber_problem(const model::PlantParams& p, const FrictionParams& f, const LoadParams& l,
                                const TruePlantSettings& s) {
  if (s.model != PlantModel::TwoChamber) return {};
  try {
    (void)TwoChamberPlant(p, f, l, s);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return {};
}

ChamberState TwoChamberPlant::at_rest(double x, double v, double PL) const noexcept {
  const double a3 = alpha_ * alpha_ * alpha_;
  const double pA = (PL + a3 * Ps_) / (1.0 + a3);
  return {x, v, pA, alpha_ * alpha_ * (Ps_ - pA)};
}

std::array<double, 4> TwoChamberPlant::normal_form(const ChamberState& x, double i, double t,
                                                   const model::Coefficients& n) const noexcept {
  // z3 = the piston's acceleration; its rate by a central difference of the acceleration along the
  // flow of the right-hand side (the two-chamber model has no closed-form jerk that is as clear).
  const ChamberState dx = derivative<false>(x, i, t);
  const double h = 1e-7;
  ChamberState xp = x, xm = x;
  for (std::size_t j = 0; j < 4; ++j) {
    xp[j] += h * dx[j];
    xm[j] -= h * dx[j];
  }
  const double jerk = (derivative<false>(xp, i, t + h)[1] - derivative<false>(xm, i, t - h)[1]) / (2.0 * h);
  const double z1 = x[0], z2 = x[1], z3 = dx[1];
  const double d = jerk - model::alpha(n, z1, z2, z3) - model::beta(n, z1, z2, z3, model::sgn(i)) * i;
  return {z1, z2, z3, d};
}

}  // namespace ehs::sim

#include "ehs/model/plant_params.hpp"

#include <cmath>

namespace ehs::model {
std::string PlantParams::validate(std::string_view prefix) const {
  if (std::string e = param::check(*this, prefix); !e.empty()) return e;
  // Individually valid values whose coefficients overflow or vanish (e.g. m = 1e-300).
  const Coefficients c = derive_coefficients(*this);
  for (const double x : {c.a1, c.a2, c.a3, c.h2, c.h3, c.bu, c.inv_m}) {
    if (!std::isfinite(x)) {
      return param::join(prefix, "m") + ", Ap, beta_e, Vt, Cd, w, kv, rho: the coefficients of (6) are not finite "
             "(a1 = " + param::format_number(c.a1) + ", a3 = " + param::format_number(c.a3) +
             ", h2 = " + param::format_number(c.h2) + ", b_u = " + param::format_number(c.bu) + ")";
    }
  }
  if (!(c.h2 > 0.0) || !(c.bu > 0.0) || !(c.a3 > 0.0)) {
    return param::join(prefix, "Ap") + ", beta_e, Vt, Cd, w, kv: the coefficients a3, h2, b_u of (6) must be > 0 "
           "(a3 = " + param::format_number(c.a3) + ", h2 = " + param::format_number(c.h2) +
           ", b_u = " + param::format_number(c.bu) + ")";
  }
  return {};
}

Coefficients derive_coefficients(const PlantParams& p) noexcept {
  Coefficients c;
  c.a1 = p.k_N_per_m / p.m_kg;
  c.a2 = p.b_Ns_per_m / p.m_kg;
  c.a3 = p.Ap_m2 / p.m_kg;
  c.h2 = 4.0 * p.beta_e_Pa * p.Ap_m2 / p.Vt_m3;
  const double Ctl = p.Cil_m5_per_Ns + 0.5 * p.Cel_m5_per_Ns;
  c.h3 = 4.0 * p.beta_e_Pa * Ctl / p.Vt_m3;
  c.bu = 4.0 * p.beta_e_Pa * p.Cd * p.w_m * p.kv_m_per_mA / (p.Vt_m3 * std::sqrt(p.rho_kg_per_m3));
  c.Ps = p.Ps_Pa;
  c.inv_m = 1.0 / p.m_kg;
  return c;
}

double hydraulic_natural_frequency_rad_s(const Coefficients& c) noexcept {
  return std::sqrt(c.a1 + c.a3 * c.h2);
}

}  // namespace ehs::model

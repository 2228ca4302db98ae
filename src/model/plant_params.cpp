// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/model/plant_params.hpp"

#include <cmath>

namespace ehs::model {
std::string PlantParams::validate(std::string_view prefix) const {
  if (std::string e = param::check(*this, prefix); !e.empty()) return e;
  // Individually valid values whose coefficients overflow or vanish (e.g. m = 1e-300): each
  // coefficient of (6) must be finite, and those the model divides by or relies on positive.
  const Coefficients c = derive_coefficients(*this);
  struct Derived {
    const char* fields;  // the fields it is made of, as "k, m"
    const char* formula;
    double value;
    bool positive;
  };
  const Derived derived[] = {{"k, m", "a1 = k/m", c.a1, false},
                             {"b, m", "a2 = b/m", c.a2, false},
                             {"Ap, m", "a3 = Ap/m", c.a3, true},
                             {"beta_e, Ap, Vt", "h2 = 4 beta_e Ap / Vt", c.h2, true},
                             {"beta_e, Cil, Cel, Vt", "h3 = 4 beta_e (Cil + Cel/2) / Vt", c.h3, false},
                             {"beta_e, Cd, w, kv, Vt, rho", "b_u = 4 beta_e Cd w kv / (Vt sqrt(rho))", c.bu, true}};
  for (const auto& d : derived) {
    if (std::isfinite(d.value) && (!d.positive || d.value > 0.0)) continue;
    std::string keys;
    std::string_view rest = d.fields;
    while (!rest.empty()) {
      const auto comma = rest.find(", ");
      keys += (keys.empty() ? "" : ", ") + param::join(prefix, rest.substr(0, comma));
      rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 2);
    }
    return keys + ": " + d.formula + " of (6) = " + param::format_number(d.value) + " must be finite" +
           (d.positive ? " and > 0" : "");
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
  // Single rod (docs/fidelity.md): the steady flow split of a symmetric valve scales the gain by
  // sqrt(2 / (1 + alpha^3)) (1 for a double rod, left out so that its arithmetic is the paper's).
  if (p.area_ratio != 1.0) c.bu *= std::sqrt(2.0 / (1.0 + p.area_ratio * p.area_ratio * p.area_ratio));
  c.Ps = p.Ps_Pa;
  c.Ps_retract = p.area_ratio == 1.0 ? p.Ps_Pa : p.area_ratio * p.Ps_Pa;
  c.inv_m = 1.0 / p.m_kg;
  return c;
}

double hydraulic_natural_frequency_rad_s(const Coefficients& c) noexcept {
  return std::sqrt(c.a1 + c.a3 * c.h2);
}

}  // namespace ehs::model

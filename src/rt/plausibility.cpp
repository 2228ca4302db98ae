#include "ehs/rt/plausibility.hpp"

#include <cmath>
#include <cstdio>

#include "ehs/model/normal_form.hpp"

namespace ehs::rt {

std::string check_model_coefficients(const model::PlantParams& plant) {
  const model::Coefficients c = model::derive_coefficients(plant);
  struct Row {
    const char* name;
    double value;
    bool positive;  // > 0 required, else >= 0
    const char* formula;
  };
  const Row rows[] = {
      {"1/m", c.inv_m, true, "1 / plant.m_kg"},
      {"a1", c.a1, false, "plant.k_N_per_m / plant.m_kg"},
      {"a2", c.a2, false, "plant.b_Ns_per_m / plant.m_kg"},
      {"a3", c.a3, true, "plant.Ap_m2 / plant.m_kg"},
      {"h2", c.h2, true, "4 plant.beta_e_Pa plant.Ap_m2 / plant.Vt_m3"},
      {"h3", c.h3, false, "4 plant.beta_e_Pa (plant.Cil_m5_per_Ns + plant.Cel_m5_per_Ns / 2) / plant.Vt_m3"},
      {"b_u", c.bu, true,
       "4 plant.beta_e_Pa plant.Cd plant.w_m plant.kv_m_per_mA / (plant.Vt_m3 sqrt(plant.rho_kg_per_m3))"},
      {"P_s", c.Ps, true, "plant.Ps_Pa"},
      {"w_h^2", c.a1 + c.a3 * c.h2, true, "a1 + a3 h2 (hydraulic natural frequency squared)"},
  };
  for (const Row& r : rows) {
    const bool ok = std::isfinite(r.value) && (r.positive ? r.value > 0.0 : r.value >= 0.0);
    if (!ok) {
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "plant: the derived coefficient %s = %s must be finite and %s (got %g); the plant "
                    "settings are individually valid but not physically plausible together",
                    r.name, r.formula, r.positive ? "> 0" : ">= 0", r.value);
      return buf;
    }
  }
  const double wh = std::sqrt(c.a1 + c.a3 * c.h2);
  if (!(wh <= kMaxHydraulicFrequency_rad_s)) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "plant: the hydraulic natural frequency sqrt(a1 + a3 h2) must be <= %g rad/s to be physically "
                  "plausible (got %g rad/s); check plant.m_kg, plant.Ap_m2, plant.beta_e_Pa, plant.Vt_m3, "
                  "plant.k_N_per_m",
                  kMaxHydraulicFrequency_rad_s, wh);
    return buf;
  }
  return {};
}

}  // namespace ehs::rt

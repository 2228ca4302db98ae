#include "ehs/model/plant_params.hpp"

#include <cmath>

namespace ehs::model {
namespace {
std::string positive(const char* name, double v) {
  if (!std::isfinite(v) || v <= 0.0) {
    return std::string("plant.") + name + ": must be finite and > 0 (got " + std::to_string(v) + ")";
  }
  return {};
}
std::string non_negative(const char* name, double v) {
  if (!std::isfinite(v) || v < 0.0) {
    return std::string("plant.") + name + ": must be finite and >= 0 (got " + std::to_string(v) + ")";
  }
  return {};
}
}  // namespace

std::string PlantParams::validate() const {
  for (auto msg : {positive("m", m_kg), non_negative("k", k_N_per_m), non_negative("b", b_Ns_per_m),
                   positive("Cd", Cd), positive("Ap", Ap_m2), positive("beta_e", beta_e_Pa),
                   positive("Vt", Vt_m3), non_negative("Cil", Cil_m5_per_Ns),
                   non_negative("Cel", Cel_m5_per_Ns), positive("w", w_m), positive("rho", rho_kg_per_m3),
                   positive("kv", kv_m_per_mA), positive("Ps", Ps_Pa)}) {
    if (!msg.empty()) return msg;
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

// Physical parameters of the valve-controlled symmetric cylinder, Table I of the paper,
// and the coefficients of the state-space model (6) derived from them.
//
//   a1 = k/m, a2 = b/m, a3 = A_p/m,
//   h2 = 4 beta_e A_p / V_t, h3 = 4 beta_e C_tl / V_t with C_tl = C_il + C_el/2   (3)-(4)
//   b_u = 4 beta_e C_d w k_v / (V_t sqrt(rho))                                    (1),(2),(4)
//
// Units: SI, except the valve current, which is in mA (k_v in m/mA). This header is pure math:
// it is used by the real-time core, so it includes the standard library only.
#pragma once

#include <array>
#include <string>

namespace ehs::model {

/// Plant parameters, Table I. Plain aggregate; call validate() before use.
struct PlantParams {
  double m_kg = 10.0;                      ///< piston + load mass
  double k_N_per_m = 5000.0;               ///< load spring
  double b_Ns_per_m = 1000.0;              ///< viscous damping
  double Cd = 0.6;                         ///< discharge coefficient [-]
  double Ap_m2 = 4.812e-4;                 ///< piston area
  double beta_e_Pa = 1.8e9;                ///< effective bulk modulus
  double Vt_m3 = 6.2e-5;                   ///< total actuator volume
  double Cil_m5_per_Ns = 2.488e-14;        ///< internal leakage
  double Cel_m5_per_Ns = 1.666e-14;        ///< external leakage
  double w_m = 5.2e-3;                     ///< spool area gradient
  double rho_kg_per_m3 = 840.0;            ///< oil density
  double kv_m_per_mA = 1.33e-5;            ///< torque-motor gain
  double Ps_Pa = 12.0e6;                   ///< supply pressure

  /// Empty if valid; otherwise the first problem, naming the field and the rule.
  [[nodiscard]] std::string validate() const;
};

/// Every field of PlantParams with its scenario key (the paper's symbol), for loaders and
/// for per-parameter operations such as uncertainty.
struct PlantField {
  const char* key;
  double PlantParams::*member;
  const char* unit;
  const char* meaning;
};
inline constexpr std::array<PlantField, 13> kPlantFields{{
    {"m", &PlantParams::m_kg, "kg", "piston + load mass"},
    {"k", &PlantParams::k_N_per_m, "N/m", "load spring"},
    {"b", &PlantParams::b_Ns_per_m, "N s/m", "viscous damping"},
    {"Cd", &PlantParams::Cd, "-", "discharge coefficient"},
    {"Ap", &PlantParams::Ap_m2, "m^2", "piston area"},
    {"beta_e", &PlantParams::beta_e_Pa, "Pa", "effective bulk modulus"},
    {"Vt", &PlantParams::Vt_m3, "m^3", "total actuator volume"},
    {"Cil", &PlantParams::Cil_m5_per_Ns, "m^5/(N s)", "internal leakage"},
    {"Cel", &PlantParams::Cel_m5_per_Ns, "m^5/(N s)", "external leakage"},
    {"w", &PlantParams::w_m, "m", "spool area gradient"},
    {"rho", &PlantParams::rho_kg_per_m3, "kg/m^3", "oil density"},
    {"kv", &PlantParams::kv_m_per_mA, "m/mA", "torque-motor gain"},
    {"Ps", &PlantParams::Ps_Pa, "Pa", "supply pressure"},
}};

/// Coefficients of (6). Derived once from PlantParams; the hot path only sees these.
struct Coefficients {
  double a1 = 0, a2 = 0, a3 = 0;  ///< k/m [1/s^2], b/m [1/s], A_p/m [m^2/kg]
  double h2 = 0, h3 = 0;          ///< 4 beta_e A_p/V_t [Pa/m], 4 beta_e C_tl/V_t [1/s]
  double bu = 0;                  ///< valve gain [Pa/(s sqrt(Pa) mA)]
  double Ps = 0;                  ///< supply pressure [Pa]
  double inv_m = 0;               ///< 1/m [1/kg]
};

/// Eq. (6) definitions. Assumes p.validate() is empty.
[[nodiscard]] Coefficients derive_coefficients(const PlantParams& p) noexcept;

/// Hydraulic natural frequency sqrt(a1 + a3 h2) [rad/s]: the fastest open-loop mode.
[[nodiscard]] double hydraulic_natural_frequency_rad_s(const Coefficients& c) noexcept;

}  // namespace ehs::model

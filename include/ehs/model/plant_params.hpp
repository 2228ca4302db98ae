// SPDX-License-Identifier: BSD-3-Clause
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

#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

namespace ehs::model {

/// Plant parameters, Table I. Plain aggregate; call validate() before use. Each field is
/// described once in describe() (key name = the paper's symbol, unit, meaning, rule).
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
  double area_ratio = 1.0;                 ///< A_B / A_A: 1 double rod (the paper), < 1 single rod

  /// Plausible ranges of the settings most often written in another unit (bar for Pa, cm^2 for
  /// m^2, ...): a slip by 1e5 or 1e-3 falls outside them and is named as such on every door (the
  /// scenario loader, Python, the C ABI and the configuration library all validate through here).
  static constexpr double kMinPs_Pa = 1e5, kMaxPs_Pa = 1e8;
  static constexpr double kMinAp_m2 = 1e-6, kMaxAp_m2 = 1.0;
  static constexpr double kMinBetaE_Pa = 1e7, kMaxBetaE_Pa = 1e10;
  static constexpr double kMinKv_m_per_mA = 1e-7, kMaxKv_m_per_mA = 1e-3;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.m_kg, {"m", "kg", "piston + load mass"}, positive());
    v.number(self.k_N_per_m, {"k", "N/m", "load spring"}, non_negative());
    v.number(self.b_Ns_per_m, {"b", "N s/m", "viscous damping"}, non_negative());
    v.number(self.Cd, {"Cd", "-", "discharge coefficient"}, positive());
    v.number(self.Ap_m2, {"Ap", "m^2", "piston area"},
             closed(kMinAp_m2, kMaxAp_m2, "1 mm^2 to 1 m^2: an area written in cm^2 or mm^2 is a unit slip"));
    v.number(self.beta_e_Pa, {"beta_e", "Pa", "effective bulk modulus"},
             closed(kMinBetaE_Pa, kMaxBetaE_Pa, "0.01 to 10 GPa: a modulus written in bar, MPa or GPa is a unit slip"));
    v.number(self.Vt_m3, {"Vt", "m^3", "total actuator volume"}, positive());
    v.number(self.Cil_m5_per_Ns, {"Cil", "m^5/(N s)", "internal leakage"}, non_negative());
    v.number(self.Cel_m5_per_Ns, {"Cel", "m^5/(N s)", "external leakage"}, non_negative());
    v.number(self.w_m, {"w", "m", "spool area gradient"}, positive());
    v.number(self.rho_kg_per_m3, {"rho", "kg/m^3", "oil density"}, positive());
    v.number(self.kv_m_per_mA, {"kv", "m/mA", "torque-motor gain"},
             closed(kMinKv_m_per_mA, kMaxKv_m_per_mA, "0.1 um/mA to 1 mm/mA: a gain written in mm/mA or um/mA is a unit slip"));
    v.number(self.Ps_Pa, {"Ps", "Pa", "supply pressure"},
             closed(kMinPs_Pa, kMaxPs_Pa, "1 to 1000 bar: a pressure written in bar or MPa is a unit slip"));
    v.number(self.area_ratio,
             {"area_ratio", "-",
              "annulus-to-bore area ratio A_B / A_A: 1 double rod (the paper's (6)), 0.5-0.7 a typical single rod "
              "(then Ap is the bore area, P_L = p_A - area_ratio p_B, Vt the equivalent volume; docs/fidelity.md)"},
             half_open(0.0, 1.0));
  }

  /// Empty if valid; otherwise the first problem, naming prefix + the field's key, the rule and
  /// the value. Besides each field's rule, the coefficients of (6) must be finite and positive
  /// where the model divides by them.
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
};

/// Coefficients of (6). Derived once from PlantParams; the hot path only sees these.
struct Coefficients {
  double a1 = 0, a2 = 0, a3 = 0;  ///< k/m [1/s^2], b/m [1/s], A_p/m [m^2/kg]
  double h2 = 0, h3 = 0;          ///< 4 beta_e A_p/V_t [Pa/m], 4 beta_e C_tl/V_t [1/s]
  double bu = 0;                  ///< valve gain [Pa/(s sqrt(Pa) mA)]
  double Ps = 0;                  ///< supply pressure [Pa]
  double Ps_retract = 0;          ///< area_ratio P_s: the retracting drop's supply term [Pa] (= P_s for a double rod)
  double inv_m = 0;               ///< 1/m [1/kg]
};

/// The valve's pressure-drop term under the square root of (6), for the direction sign_u of the
/// current: P_s - sgn(u) P_L for a double rod; for a single rod (area_ratio alpha < 1) P_s - P_L
/// extending and alpha P_s + P_L retracting (docs/fidelity.md, "Single rod"). One place for both.
[[nodiscard]] inline double valve_drop_Pa(const Coefficients& c, double sign_u, double P_L) noexcept {
  return sign_u < 0.0 ? c.Ps_retract + P_L : c.Ps - sign_u * P_L;
}

/// Eq. (6) definitions. Assumes p.validate() is empty.
[[nodiscard]] Coefficients derive_coefficients(const PlantParams& p) noexcept;

/// Hydraulic natural frequency sqrt(a1 + a3 h2) [rad/s]: the fastest open-loop mode.
[[nodiscard]] double hydraulic_natural_frequency_rad_s(const Coefficients& c) noexcept;

}  // namespace ehs::model

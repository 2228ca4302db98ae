// SPDX-License-Identifier: BSD-3-Clause
// The two-chamber model of the fit (identify.model = "two_chamber"; docs/identification.md, "The
// two-chamber fit"): the simulator's two-chamber plant (ehs/sim/two_chamber.hpp, (F1)-(F8)) in the
// groups a fit can tell apart from position and the two chamber pressures, written in T for the
// exact Jacobians of the output error (output_error.hpp). States x, v, p_A, p_B.
//
//   dx/dt   = v
//   dv/dt   = (a3 / A_A) (A_A p_A - A_B p_B - F_L - F_F(v)) - a1 x - a2 v                 (F8)
//   dp_A/dt = beta_A / (V_A + A_A x) (Q_A - A_A v - C_i (p_A - p_B) - C_e p_A)          (F4), (F5)
//   dp_B/dt = beta_B / (V_B - A_B x) (Q_B + A_B v + C_i (p_A - p_B) - C_e p_B)
//   1/beta_A = 1/beta_f(p_A) + (V_hA/V)/beta_hose + (V_cA/V)/beta_wall,  beta_f of (F7) with the
//   oil's modulus c_A V_A (chamber B: c_B V_B)                                                (F6), (F7)
//   Q_A = K (a_PA r(P_s - p_A) - a_AT r(p_A)),  Q_B = K (a_PB r(P_s - p_B) - a_BT r(p_B))  (F1)-(F3)
//   r(dp) = dp / (dp^2 + p_cr^2)^(1/4)
//
// Given (the drawings and the datasheet): A_A, alpha = A_B / A_A, P_s, the friction curve (33), the
// mid-stroke volumes V_A, V_B (dead + hose + half the swept volume: only the shape of the volumes'
// change with x), the valve's rated current, opening limit, laps, null leakage K a_0 and laminar
// transition p_cr, the external leakage C_e, the entrained air, the hoses' and walls' compliance
// and the spool's dynamics (actuator.spool: the logged coil current goes through them before the
// fit, fit_two_chamber). Fitted: a1 = k/m, a2 = b/m, a3 = A_A/m, c_A = beta_oil / V_A and c_B =
// beta_oil / V_B (the oil's stiffness per mid-stroke volume of each chamber: two groups, so that
// an error in either volume of the drawing is taken up), K (the edge flow coefficient per unit of
// the rated opening), C_i (cross-piston leakage) and F_L.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "ehs/identify/fit.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/sim/sensors.hpp"
#include "ehs/sim/two_chamber.hpp"

namespace ehs::identify {

struct ModelTwoChamber {
  static constexpr std::size_t kStates = 4;
  static constexpr std::size_t kGroups = 8;

  static constexpr std::array<double, kStates> kStateScale{0.01, 0.1, 1e6, 1e6};
  enum Group : std::size_t { A1, A2, A3, CA, CB, KQ, CI, FL };
  static constexpr std::array<GroupInfo, kGroups> kInfo{{
      {"a1", "1/s^2", "k/m: spring over mass", true,
       "the spring needs position excursions of several mm at low frequency"},
      {"a2", "1/s", "b/m: viscous damping over mass", true,
       "damping needs velocity excitation across the band"},
      {"a3", "m^2/kg", "A_A/m: bore area over mass (A_A given: the mass)", true,
       "the mass needs acceleration: excitation up to the hydraulic natural frequency"},
      {"c_A", "Pa/m^3", "beta_oil / V_A: the oil's stiffness per mid-stroke volume of chamber A", true,
       "chamber A's stiffness needs p_A to vary with the flow"},
      {"c_B", "Pa/m^3", "beta_oil / V_B: the oil's stiffness per mid-stroke volume of chamber B", true,
       "chamber B's stiffness needs p_B to vary with the flow"},
      {"K", "m^3/(s sqrt(Pa))", "the valve's edge flow coefficient per unit of the rated opening", true,
       "the valve gain needs a varying current"},
      {"C_i", "m^5/(N s)", "cross-piston leakage", true,
       "leakage needs a pressure difference held over seconds (a load, or a longer log)"},
      {"F_L", "N", "constant external load force", false, "the load needs a held pressure"},
  }};

  struct Known {
    double Ap_m2 = 1e-3;       ///< A_A
    double area_ratio = 1.0;   ///< alpha = A_B / A_A
    double Ps_Pa = 12e6;
    sim::FrictionParams friction;
    double V_A_m3 = 1e-4, V_B_m3 = 1e-4;  ///< mid-stroke volumes (dead + hose + half the swept volume)
    double rated_current_mA = 40.0, opening_limit = 1e9;
    double lap_PA = 0, lap_BT = 0, lap_PB = 0, lap_AT = 0;
    double null_flow_coefficient = 0.0;  ///< K a_0 of (F1): the datasheet's null leakage (not scaled by K)
    double transition_Pa = 1e3;    ///< p_cr of (F2), at least 1 kPa (a finite derivative at dp = 0)
    double Ce_m5_per_Ns = 0.0;     ///< external leakage of each chamber
    double hose_A_m3 = 0.0, hose_B_m3 = 0.0;  ///< hose volumes (part of V_A, V_B)
    double air_fraction = 0.0, atmospheric_Pa = 101325.0;
    double inv_beta_hose = 0.0, inv_beta_wall = 0.0;  ///< 1 / modulus; 0: rigid
    sim::SpoolParams spool;        ///< between the logged coil current and the flow
  };

  template <class T>
  static T root(const T& dp, double pcr) {
    using std::sqrt;
    return dp / sqrt(sqrt(dp * dp + pcr * pcr));
  }

  /// The chamber's effective bulk modulus (F6), (F7) at pressure p and volume V (hose Vh) for the
  /// oil's modulus b (as sim::TwoChamberPlant).
  template <class T>
  static T bulk_modulus(const Known& k, const T& b, const T& p, const T& V, double Vh) {
    T inv = 1.0 / b;
    if (k.air_fraction > 0.0) {
      T p_abs = p + k.atmospheric_Pa;
      if (p_abs < T(1.0)) p_abs = T(1.0);
      const T r = k.air_fraction * k.atmospheric_Pa / p_abs;
      inv = (1.0 + r * b / p_abs) / (b * (1.0 + r));
    }
    return 1.0 / (inv + (Vh / V) * k.inv_beta_hose + ((V - Vh) / V) * k.inv_beta_wall);
  }

  /// dx/dt for the groups g and the (spool's) current u [mA]. T: double or ceres::Jet.
  template <class T>
  static void rhs(const Known& k, const T* g, const T* x, double u, T* dx) {
    const T v = x[1];
    const T ff = friction_force(k.friction, v);
    const double s = std::clamp(u / k.rated_current_mA, -k.opening_limit, k.opening_limit);
    const double aPA = std::max(s - k.lap_PA, 0.0), aBT = std::max(s - k.lap_BT, 0.0);
    const double aPB = std::max(-s - k.lap_PB, 0.0), aAT = std::max(-s - k.lap_AT, 0.0);
    const double AA = k.Ap_m2, AB = k.area_ratio * k.Ap_m2, pcr = k.transition_Pa, K0 = k.null_flow_coefficient;
    const T pA = x[2], pB = x[3];
    const T rPA = root(k.Ps_Pa - pA, pcr), rAT = root(pA, pcr), rPB = root(k.Ps_Pa - pB, pcr), rBT = root(pB, pcr);
    const T QA = g[KQ] * (aPA * rPA - aAT * rAT) + K0 * (rPA - rAT);  // (F1)-(F3)
    const T QB = g[KQ] * (aPB * rPB - aBT * rBT) + K0 * (rPB - rBT);
    const T qi = g[CI] * (pA - pB);
    dx[0] = v;
    dx[1] = g[A3] / AA * (AA * pA - AB * pB - g[FL] - ff) - g[A1] * x[0] - g[A2] * v;           // (F8)
    const T VA = k.V_A_m3 + AA * x[0], VB = k.V_B_m3 - AB * x[0];                              // (F4)
    const T bA = bulk_modulus(k, T(g[CA] * k.V_A_m3), pA, VA, k.hose_A_m3);                     // (F6), (F7)
    const T bB = bulk_modulus(k, T(g[CB] * k.V_B_m3), pB, VB, k.hose_B_m3);
    dx[2] = bA / VA * (QA - AA * v - qi - k.Ce_m5_per_Ns * pA);  // (F5)
    dx[3] = bB / VB * (QB + AB * v + qi - k.Ce_m5_per_Ns * pB);
  }

  /// sqrt(a1 + (a3 / A_A)(A_A^2 c_A + A_B^2 c_B)) [rad/s] (sets the RK4 step).
  [[nodiscard]] static double natural_frequency_rad_s(const Known& k, const std::array<double, kGroups>& g) {
    const double AA = k.Ap_m2, AB = k.area_ratio * k.Ap_m2;
    return std::sqrt(g[A1] + g[A3] / AA * (AA * AA * g[CA] + AB * AB * g[CB]));
  }

  // ---- what the generic output-error fit asks of a model: p_A and p_B are compared with the log
  /// The input of the RK4: with spool dynamics, their output at the rows (spool_current_mA), linear
  /// in between; an ideal spool (order 0): the logged current, held over each interval.
  [[nodiscard]] static bool linear_input(const Known& k) { return k.spool.order != 0; }
  [[nodiscard]] static std::size_t pressure_channels(const AxisLog&) { return 2; }
  [[nodiscard]] static const std::vector<double>& pressure_column(const AxisLog& log, std::size_t c) {
    return c == 0 ? log.pressure_A_Pa : log.pressure_B_Pa;
  }
  [[nodiscard]] static const char* pressure_column_name(std::size_t c) { return c == 0 ? kLogPressureA : kLogPressureB; }
  template <class T>
  static T pressure_output(const T* x, std::size_t c) {
    return x[2 + c];
  }
  /// x, v and the smoothed chamber pressures p (clamped to [-0.05, 1.05] P_s).
  [[nodiscard]] static std::array<double, kStates> state_from_log(const Known& known,
                                                                  const std::array<double, kGroups>& g, double x,
                                                                  double v, double a, const double* p);
  static bool state_bounds(const Known& k, std::size_t i, double& lo, double& hi) {
    if (i < 2) return false;
    lo = -0.05 * k.Ps_Pa;
    hi = 1.05 * k.Ps_Pa;
    return true;
  }

  /// What the fit takes from the scenario (its nominal [plant], [true_plant] geometry and valve,
  /// [friction], actuator.spool). Throws IdentifyError naming the setting if the scenario cannot
  /// give it (true_plant.model not two_chamber, dead volumes not given).
  [[nodiscard]] static Known known_of(const scenario::Scenario& s);
  /// The groups of a plant (params, [true_plant] settings, constant load): c_A = beta_e / V_A,
  /// c_B = beta_e / V_B (plant.beta_e is the oil's modulus of sim::TwoChamberPlant).
  [[nodiscard]] static std::array<double, kGroups> groups_of(const model::PlantParams& p,
                                                             const sim::TruePlantSettings& tp,
                                                             const sim::FrictionParams& friction, double load_N);
  /// The scenario whose simulated plant is the two-chamber plant of the groups g (identified.toml):
  /// m, k, b, beta_e = c_A V_A, chamber B's dead volume (then its hose) from c_B, the valve in
  /// the paper's sizing with k_v from K (its null leakage as given), C_il from C_i, the
  /// constant load F_L; the controller's model [plant] gets the equivalent V_t = 4 beta_e /
  /// (c_A + alpha^2 c_B). Throws IdentifyError if chamber B's volume cannot hold c_B.
  [[nodiscard]] static scenario::Scenario scenario_of(const std::array<double, kGroups>& g,
                                                      const scenario::Scenario& base);
};

/// The logged coil current (held over each interval) through the spool's dynamics
/// (actuator.spool; at rest at the first row): the spool's output at each row, and (rate, if given;
/// order 2 only, whose rate is continuous; else left empty) its rate there, from which the fit's RK4
/// interpolates it cubically between the rows (linearly for order 1). Order 0: the current itself.
[[nodiscard]] std::vector<double> spool_current_mA(const AxisLog& log, const sim::SpoolParams& spool,
                                                   std::vector<double>* rate = nullptr);

/// Fits ModelTwoChamber to the log (its first 1 - validation_fraction of the rows: the current
/// through known.spool first) and validates the estimate on the rest. The log must have the
/// pressure_A_Pa and pressure_B_Pa columns (IdentifyError naming the missing one).
[[nodiscard]] FitResult fit_two_chamber(const AxisLog& log, const ModelTwoChamber::Known& known,
                                        const std::array<double, ModelTwoChamber::kGroups>& nominal,
                                        const FitOptions& o = {});

}  // namespace ehs::identify

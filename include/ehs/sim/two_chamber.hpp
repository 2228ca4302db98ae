// SPDX-License-Identifier: BSD-3-Clause
// The two-chamber valve-controlled cylinder: a second simulated ("true") plant beside the
// load-pressure model (5)-(6) (true_plant.hpp), with what a real axis has and (6) has not:
// two chamber pressures, a 4/3 servo valve with four metering edges, laps, a flow limit and a
// laminar transition, entrained air and hose compliance, relief valves, a cavitation floor and end
// stops; single-rod (A_B = alpha A_A) or double-rod. docs/fidelity.md derives it and shows how
// (6) is its limit.
//
//   openings (fractions of the rated opening s = i / i_N, |s| <= s_max; lap > 0 overlap, < 0 underlap):
//     a_PA = max(s - lap_PA, 0) + a_0,  a_BT = max(s - lap_BT, 0) + a_0,
//     a_PB = max(-s - lap_PB, 0) + a_0, a_AT = max(-s - lap_AT, 0) + a_0           (F1)
//   edge flow with a laminar transition:  q = K a dp / (dp^2 + p_cr^2)^(1/4)          (F2)
//     K = Q_N / sqrt(dp_N) (datasheet: rated flow at a rated drop per edge), or
//     K = C_d w k_v i_N sqrt(2 / rho) (the paper's (1): the opening is k_v i)
//   Q_A = q_PA - q_AT,  Q_B = q_PB - q_BT                                            (F3)
//   V_A = V_A0 + V_hA + A_A (L/2 + x),  V_B = V_B0 + V_hB + A_B (L/2 - x)             (F4)
//   dp_A/dt = beta_A / V_A (Q_A - A_A v - C_i (p_A - p_B) - C_e p_A - q_rA)          (F5)
//   dp_B/dt = beta_B / V_B (Q_B + A_B v + C_i (p_A - p_B) - C_e p_B - q_rB)          (F5)
//   1/beta = 1/beta_f(p) + (V_h/V)/beta_hose + (V_cyl/V)/beta_wall                    (F6)
//   beta_f(p) = beta_oil (1 + r) / (1 + r beta_oil / p_abs),  r = a_air (p_atm / p_abs)  (F7)
//   m dv/dt = p_A A_A - p_B A_B - k x - b v - F_F(v) - F_L(t) + F_stop                 (F8)
//   F_stop = max(0, k_s d + c_s dd/dt) for the penetration d > 0 beyond +-L/2 (pushes back) (F9)
//
// (F7) is the isothermal mixture of oil and entrained air (a_air: the air's volume fraction at
// atmospheric pressure). Pressures are gauge (tank = 0). Below the cavitation floor p_cav no
// pressure falls: a falling pressure's rate is multiplied by a smoothstep that reaches 0 at
// p_cav (F10). The relief valves (one per chamber, to tank) open linearly above p_relief.
// The paper's (6) with P_L = p_A - p_B is the limit: double rod, critically lapped (lap = 0,
// a_0 = 0, p_cr = 0), ideal spool, no air or hoses, volumes frozen at mid-stroke (V_A = V_B =
// V_t/2), all leakage internal (C_i = C_il + C_el/2, C_e = 0), far from the stops.
//
// Single rod: the load pressure is P_L = p_A - alpha p_B (the force is A_A P_L), the pressure
// sensors and the trace's x3 report it.
#pragma once

#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"
#include "ehs/model/plant_params.hpp"
#include "ehs/sim/true_plant.hpp"

namespace ehs::sim {

/// Which model the simulator integrates as the true plant.
enum class PlantModel { LoadPressure, TwoChamber };

enum class ChamberVolumes { Stroke, MidStroke };
enum class ValveSizing { Paper, Datasheet };

namespace detail {
/// >= 0, or NaN for "derived" (the note says from what).
constexpr param::Range non_negative_or_nan(const char* note) noexcept {
  param::Range r = param::non_negative(note);
  r.allow_nan = true;
  return r;
}
}  // namespace detail

/// The cylinder. Areas, mass, leakage, spring and damping are the simulated plant's
/// (plant.* with uncertainty.*): A_A = A_p, A_B = area_ratio A_p.
struct CylinderParams {
  double stroke_m = 0.086;  ///< L: the piston moves in [-L/2, L/2] from mid-stroke
  double dead_volume_A_m3 = std::numeric_limits<double>::quiet_NaN();
  double dead_volume_B_m3 = std::numeric_limits<double>::quiet_NaN();
  double hose_volume_A_m3 = 0.0;
  double hose_volume_B_m3 = 0.0;
  ChamberVolumes volumes = ChamberVolumes::Stroke;
  double external_leakage_share = 0.0;  ///< share of C_el leaking from each chamber to tank, C_e = share C_el

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.stroke_m, {"stroke_m", "m", "cylinder stroke L: the piston moves in [-L/2, L/2]; end stops beyond"},
             positive());
    v.number(self.dead_volume_A_m3,
             {"dead_volume_A_m3", "m^3", "dead volume of chamber A (cylinder end, ports; the hose apart)"},
             detail::non_negative_or_nan("NaN = derived: equal dead volumes with V_A + V_B = plant V_t at mid-stroke"));
    v.number(self.dead_volume_B_m3, {"dead_volume_B_m3", "m^3", "dead volume of chamber B (the hose apart)"},
             detail::non_negative_or_nan("NaN = derived, as dead_volume_A_m3"));
    v.number(self.hose_volume_A_m3, {"hose_volume_A_m3", "m^3", "volume of the hose or pipe between valve port A and chamber A"},
             non_negative());
    v.number(self.hose_volume_B_m3, {"hose_volume_B_m3", "m^3", "volume of the hose or pipe between valve port B and chamber B"},
             non_negative());
    v.choice(self.volumes, {"chamber_volumes", "-", "chamber volumes vary with the piston (stroke) or are frozen at mid-stroke (the assumption of (6))"},
             Choices<ChamberVolumes>{{{"stroke", ChamberVolumes::Stroke}, {"mid_stroke", ChamberVolumes::MidStroke}}});
    v.number(self.external_leakage_share,
             {"external_leakage_share", "-",
              "C_e = share * plant.Cel leaks from each chamber to tank; the rest, C_i = Cil + (1 - share) Cel / 2, "
              "crosses the piston (0: the P_L leakage of (6) exactly)"},
             closed(0.0, 1.0));
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

/// The 4/3 servo valve: flow gain (the datasheet's rated flow or the paper's C_d w k_v),
/// flow limit, laps, null leakage, laminar transition. The spool's dynamics are actuator.spool.
struct ServoValveParams {
  ValveSizing sizing = ValveSizing::Paper;
  double rated_current_mA = 50.0;        ///< i_N: the current of the rated opening s = 1
  double rated_flow_m3_per_s = 2.5e-4;   ///< Q_N per edge at rated_drop_Pa and i_N (datasheet sizing)
  double rated_drop_Pa = 3.5e6;          ///< dp_N per edge (datasheets: 35 bar per edge, 70 bar per valve)
  double opening_limit = std::numeric_limits<double>::infinity();  ///< s_max: the spool's stroke
  double lap_PA = 0.0, lap_BT = 0.0, lap_PB = 0.0, lap_AT = 0.0;   ///< per edge, fractions of the rated opening
  double null_leakage_m3_per_s = 0.0;  ///< P -> T flow at null, at supply pressure
  double transition_Pa = 0.0;          ///< p_cr of (F2); 0 = turbulent down to zero drop

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.choice(self.sizing, {"sizing", "-", "edge flow gain: the paper's C_d w k_v (plant.*) or a datasheet's rated flow"},
             Choices<ValveSizing>{{{"paper", ValveSizing::Paper}, {"datasheet", ValveSizing::Datasheet}}});
    v.number(self.rated_current_mA, {"rated_current_mA", "mA", "current of the rated (full) opening s = 1"}, positive());
    v.number(self.rated_flow_m3_per_s,
             {"rated_flow_m3_per_s", "m^3/s", "sizing = datasheet: rated flow per edge at rated_drop_Pa and rated current"},
             positive());
    v.number(self.rated_drop_Pa, {"rated_drop_Pa", "Pa", "sizing = datasheet: pressure drop per edge of the rated flow"},
             positive());
    v.number(self.opening_limit, {"opening_limit", "-", "spool stroke as a fraction of the rated opening (flow saturation)"},
             Range{0.0, std::numeric_limits<double>::infinity(), false, true, true, "inf = none"});
    v.number(self.lap_PA, {"lap_PA", "-", "lap of edge P->A, fraction of the rated opening (> 0 overlap, < 0 underlap)"},
             closed(-0.5, 0.5));
    v.number(self.lap_BT, {"lap_BT", "-", "lap of edge B->T (as lap_PA)"}, closed(-0.5, 0.5));
    v.number(self.lap_PB, {"lap_PB", "-", "lap of edge P->B (as lap_PA)"}, closed(-0.5, 0.5));
    v.number(self.lap_AT, {"lap_AT", "-", "lap of edge A->T (as lap_PA)"}, closed(-0.5, 0.5));
    v.number(self.null_leakage_m3_per_s,
             {"null_leakage_m3_per_s", "m^3/s", "P->T leakage flow at null (ports blocked at half supply), at plant.Ps"},
             non_negative());
    v.number(self.transition_Pa, {"transition_Pa", "Pa", "laminar transition p_cr of the edge flow (F2); 0 = none"},
             non_negative());
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

/// Oil, entrained air, hose and wall compliance, cavitation floor, relief valves.
struct FluidParams {
  double air_fraction = 0.0;        ///< a_air: entrained air's volume fraction at atmospheric pressure
  double atmospheric_Pa = 101325.0; ///< p_atm: absolute pressure of the tank
  double beta_hose_Pa = std::numeric_limits<double>::infinity();  ///< hose wall stiffness
  double beta_wall_Pa = std::numeric_limits<double>::infinity();  ///< cylinder wall stiffness
  double cavitation_Pa = -0.09e6;   ///< p_cav (gauge): no pressure falls below it
  double relief_Pa = std::numeric_limits<double>::infinity();     ///< cracking pressure of the chamber relief valves
  double relief_gain_m3_per_s_Pa = 1e-10;  ///< relief flow per Pa above the cracking pressure

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.air_fraction, {"air_fraction", "-", "entrained air: volume fraction at atmospheric pressure (0.005 = 0.5 %)"},
             closed(0.0, 0.2));
    v.number(self.atmospheric_Pa, {"atmospheric_Pa", "Pa", "absolute pressure of the tank (pressures are gauge)"}, positive());
    v.number(self.beta_hose_Pa, {"beta_hose_Pa", "Pa", "effective bulk modulus of the hose walls (F6)"},
             Range{0.0, std::numeric_limits<double>::infinity(), false, true, true, "inf = rigid"});
    v.number(self.beta_wall_Pa, {"beta_wall_Pa", "Pa", "effective bulk modulus of the cylinder walls (F6)"},
             Range{0.0, std::numeric_limits<double>::infinity(), false, true, true, "inf = rigid"});
    v.number(self.cavitation_Pa, {"cavitation_Pa", "Pa", "cavitation floor (gauge): no chamber pressure falls below it"},
             finite("> -atmospheric_Pa"));
    v.number(self.relief_Pa, {"relief_Pa", "Pa", "cracking pressure of the chamber relief valves (to tank)"},
             Range{0.0, std::numeric_limits<double>::infinity(), false, true, true, "inf = none"});
    v.number(self.relief_gain_m3_per_s_Pa, {"relief_gain_m3_per_s_Pa", "m^3/(s Pa)", "relief flow per Pa above relief_Pa"},
             positive());
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
};

/// The end stops: stiff spring and damper contacts beyond +-L/2 that only push.
struct EndStopParams {
  double stiffness_N_per_m = 1e8;
  double damping_Ns_per_m = 6e4;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.stiffness_N_per_m, {"stiffness_N_per_m", "N/m", "end-stop contact stiffness k_s (F9)"}, positive());
    v.number(self.damping_Ns_per_m, {"damping_Ns_per_m", "N s/m", "end-stop contact damping c_s (F9)"}, non_negative());
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

/// [true_plant]: which model is simulated, and the two-chamber plant's own settings.
struct TruePlantSettings {
  PlantModel model = PlantModel::LoadPressure;
  CylinderParams cylinder;
  ServoValveParams valve;
  FluidParams fluid;
  EndStopParams end_stops;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.choice(self.model, {"model", "-", "simulated plant: the load-pressure model (6) or the two-chamber cylinder (docs/fidelity.md)"},
             Choices<PlantModel>{{{"load_pressure", PlantModel::LoadPressure}, {"two_chamber", PlantModel::TwoChamber}}});
    v.section(self.cylinder, {"cylinder", "-", "two-chamber plant: cylinder volumes and stroke"});
    v.section(self.valve, {"valve", "-", "two-chamber plant: the servo valve's metering edges"});
    v.section(self.fluid, {"fluid", "-", "two-chamber plant: oil, air, hoses, cavitation, relief"});
    v.section(self.end_stops, {"end_stops", "-", "two-chamber plant: end-stop contacts"});
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
};

/// State of the two-chamber plant: x [m], v [m/s], p_A [Pa], p_B [Pa].
using ChamberState = std::array<double, 4>;

/// What the right-hand side computes besides the derivative (for traces and the mass balance).
struct ChamberFlows {
  double Q_A = 0, Q_B = 0;            ///< valve flows into A and B [m^3/s]
  double leak_A = 0, leak_B = 0;      ///< leakage + relief out of A and B [m^3/s]
  double V_A = 0, V_B = 0;            ///< chamber volumes [m^3]
  double beta_A = 0, beta_B = 0;      ///< effective bulk moduli [Pa]
  double F_stop = 0;                  ///< end-stop contact force [N], pushes back into the stroke
};

/// The two-chamber plant (F1)-(F10).
class TwoChamberPlant {
 public:
  /// true_params: the simulated plant's (6) parameters (mass, areas, leakage, the paper's valve
  /// gain, supply). Throws std::invalid_argument naming the setting if anything is invalid
  /// (e.g. derived dead volumes < 0: V_t too small for the stroke).
  TwoChamberPlant(const model::PlantParams& true_params, const FrictionParams& friction, const LoadParams& load,
                  const TruePlantSettings& settings);

  /// dx/dt for the equivalent valve current i_mA (the spool's output).
  template <bool TanhViaExp = true>
  [[nodiscard]] ChamberState derivative(const ChamberState& x, double i_mA, double t,
                                        ChamberFlows* flows = nullptr) const noexcept;

  /// The load pressure P_L = p_A - alpha p_B (the force is A_A P_L).
  [[nodiscard]] double load_pressure_Pa(const ChamberState& x) const noexcept { return x[2] - alpha_ * x[3]; }
  /// Chamber pressures at rest for a load pressure P_L: p_A - alpha p_B = P_L, and the split of a
  /// symmetric valve's steady extension, p_B = alpha^2 (P_s - p_A) (p_A = p_B = (P_s +- P_L)/2 for alpha = 1).
  [[nodiscard]] ChamberState at_rest(double x_m, double v_m_per_s, double P_L_Pa) const noexcept;
  /// True normal form z1..z4 of (7)-(9) against the nominal coefficients, as TruePlant::normal_form.
  [[nodiscard]] std::array<double, 4> normal_form(const ChamberState& x, double i_mA, double t,
                                                  const model::Coefficients& nominal) const noexcept;

  [[nodiscard]] double supply_Pa() const noexcept { return Ps_; }
  [[nodiscard]] double half_stroke_m() const noexcept { return half_L_; }
  [[nodiscard]] double area_A_m2() const noexcept { return AA_; }
  [[nodiscard]] double area_ratio() const noexcept { return alpha_; }
  [[nodiscard]] double cavitation_Pa() const noexcept { return fluid_.cavitation_Pa; }
  /// Static penetration of an end stop under the largest hydraulic force P_s A_A [m].
  [[nodiscard]] double static_penetration_m() const noexcept { return Ps_ * AA_ / stop_.stiffness_N_per_m; }
  /// The fluid's own bulk modulus at gauge pressure p (F7).
  [[nodiscard]] double fluid_bulk_modulus_Pa(double p_Pa) const noexcept;

 private:
  double m_, k_, b_, AA_, AB_, alpha_, Ci_, Ce_, Ps_, beta_oil_, half_L_;
  double VA0_, VB0_, VhA_, VhB_;
  double K_, i_N_, s_max_, a0_;
  FrictionParams f_;
  LoadParams l_;
  FluidParams fluid_;
  EndStopParams stop_;
  ServoValveParams valve_;
  bool frozen_;
};

/// Empty if a TwoChamberPlant can be made from these (model = two_chamber) or the model is the
/// load-pressure one; else the constructor's message (naming the setting and the rule).
[[nodiscard]] std::string two_chamber_problem(const model::PlantParams& true_params, const FrictionParams& friction,
                                              const LoadParams& load, const TruePlantSettings& settings);

// ---- inline right-hand side (evaluated at every integrator stage)

namespace detail {
/// q / (K a) of (F2): dp / (dp^2 + p_cr^2)^(1/4); sgn(dp) sqrt(|dp|) for p_cr = 0.
inline double edge_root(double dp, double p_cr) noexcept {
  if (p_cr == 0.0) return std::copysign(std::sqrt(std::abs(dp)), dp);
  return dp / std::sqrt(std::sqrt(dp * dp + p_cr * p_cr));
}
/// (F10): the share of a falling pressure's rate kept at p, 0 at the floor, 1 from floor + width up.
inline double cavitation_factor(double p, double floor, double width) noexcept {
  const double s = (p - floor) / width;
  if (s <= 0.0) return 0.0;
  if (s >= 1.0) return 1.0;
  return s * s * (3.0 - 2.0 * s);
}
inline constexpr double kCavitationWidth_Pa = 2.0e4;
}  // namespace detail

inline double TwoChamberPlant::fluid_bulk_modulus_Pa(double p) const noexcept {
  if (!(fluid_.air_fraction > 0.0)) return beta_oil_;
  const double p_abs = std::max(p + fluid_.atmospheric_Pa, 1.0);  // (F7) isothermal oil-air mixture
  const double r = fluid_.air_fraction * fluid_.atmospheric_Pa / p_abs;
  return beta_oil_ * (1.0 + r) / (1.0 + r * beta_oil_ / p_abs);
}

template <bool TanhViaExp>
inline ChamberState TwoChamberPlant::derivative(const ChamberState& x, double i, double t,
                                                ChamberFlows* out) const noexcept {
  const double pos = x[0], vel = x[1], pA = x[2], pB = x[3];
  // (F1) openings as fractions of the rated opening.
  double s = i / i_N_;
  s = s > s_max_ ? s_max_ : (s < -s_max_ ? -s_max_ : s);
  const double aPA = std::max(s - valve_.lap_PA, 0.0) + a0_, aBT = std::max(s - valve_.lap_BT, 0.0) + a0_;
  const double aPB = std::max(-s - valve_.lap_PB, 0.0) + a0_, aAT = std::max(-s - valve_.lap_AT, 0.0) + a0_;
  // (F2), (F3)
  const double pcr = valve_.transition_Pa;
  const double QA = K_ * (aPA * detail::edge_root(Ps_ - pA, pcr) - aAT * detail::edge_root(pA, pcr));
  const double QB = K_ * (aPB * detail::edge_root(Ps_ - pB, pcr) - aBT * detail::edge_root(pB, pcr));
  // (F4)
  const double xv = frozen_ ? 0.0 : pos;
  const double VcA = VA0_ + AA_ * (half_L_ + xv), VcB = VB0_ + AB_ * (half_L_ - xv);
  const double VA = VcA + VhA_, VB = VcB + VhB_;
  // (F6), (F7)
  auto beta = [&](double p, double V, double Vh, double Vc) {
    double inv = 1.0 / fluid_bulk_modulus_Pa(p);
    if (std::isfinite(fluid_.beta_hose_Pa)) inv += (Vh / V) / fluid_.beta_hose_Pa;
    if (std::isfinite(fluid_.beta_wall_Pa)) inv += (Vc / V) / fluid_.beta_wall_Pa;
    return 1.0 / inv;
  };
  const double bA = beta(pA, VA, VhA_, VcA), bB = beta(pB, VB, VhB_, VcB);
  const double qi = Ci_ * (pA - pB);
  const double rA = pA > fluid_.relief_Pa ? fluid_.relief_gain_m3_per_s_Pa * (pA - fluid_.relief_Pa) : 0.0;
  const double rB = pB > fluid_.relief_Pa ? fluid_.relief_gain_m3_per_s_Pa * (pB - fluid_.relief_Pa) : 0.0;
  const double leakA = qi + Ce_ * pA + rA, leakB = -qi + Ce_ * pB + rB;
  // (F5) with the cavitation floor (F10)
  double dpA = bA / VA * (QA - AA_ * vel - leakA);
  double dpB = bB / VB * (QB + AB_ * vel - leakB);
  if (dpA < 0.0) dpA *= detail::cavitation_factor(pA, fluid_.cavitation_Pa, detail::kCavitationWidth_Pa);
  if (dpB < 0.0) dpB *= detail::cavitation_factor(pB, fluid_.cavitation_Pa, detail::kCavitationWidth_Pa);
  // (F9) end stops
  double Fs = 0.0;
  if (pos > half_L_) {
    Fs = -std::max(0.0, stop_.stiffness_N_per_m * (pos - half_L_) + stop_.damping_Ns_per_m * vel);
  } else if (pos < -half_L_) {
    Fs = std::max(0.0, stop_.stiffness_N_per_m * (-half_L_ - pos) - stop_.damping_Ns_per_m * vel);
  }
  // (F8)
  const double acc =
      (pA * AA_ - pB * AB_ - k_ * pos - b_ * vel - friction_force_N<TanhViaExp>(f_, vel) - load_force_N(l_, t) + Fs) / m_;
  if (out != nullptr) *out = {QA, QB, leakA, leakB, VA, VB, bA, bB, Fs};
  return {vel, acc, dpA, dpB};
}

}  // namespace ehs::sim

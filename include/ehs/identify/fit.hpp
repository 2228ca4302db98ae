// SPDX-License-Identifier: BSD-3-Clause
// Grey-box identification of a plant model from a logged excitation experiment
// (docs/identification.md):
//
//   1. equation error: the force balance (5) is linear in (m, k, b, F_L) and the continuity
//      equation (6) linear in (h2, h3, b_u) once x, dx/dt, d2x/dt2 and dP_L/dt come from a
//      Savitzky-Golay filter; its solution is the starting point (the scenario's nominal values
//      where it is not available: no pressure column, or an implausible solution);
//   2. output error over multiple-shooting segments: every segment of segment_s seconds starts
//      from a free state s_j, is integrated with a fixed-step RK4 under the logged (held) current,
//      and its simulated position (and load pressure, where logged) is compared with the log
//      through a robust (Huber) transformation of each normalised residual; continuity residuals
//      tie the end of segment j to s_{j+1}. Jacobians: the RK4 recursion differentiated exactly
//      (ceres::Jet through ceres::AutoDiffCostFunction), not finite differences;
//   3. covariance of the groups from ceres::Covariance, scaled by the residual variance.
//
// The model is a template argument (a right-hand side in the groups, with its known constants),
// so another plant model (e.g. one with two chambers) plugs in beside Model6 below.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "ehs/model/describe.hpp"
#include "ehs/model/plant_params.hpp"
#include "ehs/sim/true_plant.hpp"

namespace ehs::identify {

/// The log's columns. Required: time_s (finite, strictly increasing), current_mA (the current
/// applied on [t_k, t_k+1)), position_m; optional load_pressure_Pa and (the two-chamber fit) pressure_A_Pa, pressure_B_Pa. Other columns
/// are ignored.
inline constexpr const char* kLogTime = "time_s";
inline constexpr const char* kLogCurrent = "current_mA";
inline constexpr const char* kLogPosition = "position_m";
inline constexpr const char* kLogPressure = "load_pressure_Pa";
inline constexpr const char* kLogPressureA = "pressure_A_Pa";
inline constexpr const char* kLogPressureB = "pressure_B_Pa";

/// A logged experiment: one row per sample, the current held until the next sample.
struct AxisLog {
  std::vector<double> t_s;
  std::vector<double> current_mA;
  std::vector<double> position_m;
  std::vector<double> load_pressure_Pa;  ///< empty: not logged
  std::vector<double> pressure_A_Pa;     ///< chamber A (two-chamber fit); empty: not logged
  std::vector<double> pressure_B_Pa;     ///< chamber B; empty: not logged
  /// d(current)/dt at each row where the current is a smooth signal (the two-chamber fit's spool
  /// output, spool_current_mA), for the RK4's cubic input; empty: none (not read from a file).
  std::vector<double> current_rate_mA_per_s;
  [[nodiscard]] bool has_pressure() const noexcept { return !load_pressure_Pa.empty(); }
  [[nodiscard]] std::size_t size() const noexcept { return t_s.size(); }
};

/// F_F(v) of (33) as the models' right-hand sides need it, in T: double, or a ceres::Jet (any type
/// with the value .a and the derivatives .v). The value is sim::friction_force_N<true> (the tanh
/// through std::exp, the same expression); a Jet's derivatives are dF/dv times v's, dF/dv written
/// out below: one scaling of v's derivatives instead of the Jet arithmetic of the formula and a
/// second transcendental (the fit's hottest lines: bench/bench_identify.cpp).
inline double friction_and_slope(const sim::FrictionParams& f, double v, double& dfdv) noexcept {
  const double q = v / f.cs_m_per_s;
  const double y = f.tanh_slope_s_per_m * v;
  const double th = sim::detail::tanh_via_exp(y);
  const double e = std::exp(-q * q);
  const double stick = f.fc_N + (f.fs_N - f.fc_N) * e;
  dfdv = f.fv_Ns_per_m + f.tanh_slope_s_per_m * (1.0 - th * th) * stick -
         th * (f.fs_N - f.fc_N) * e * 2.0 * q / f.cs_m_per_s;
  return f.fv_Ns_per_m * v + th * stick;  // (33)
}
template <class T>
T friction_force(const sim::FrictionParams& f, const T& v) {
  double slope = 0.0;
  if constexpr (std::is_same_v<T, double>) {
    return friction_and_slope(f, v, slope);
  } else {
    const double value = friction_and_slope(f, v.a, slope);
    T r = v * slope;
    r.a = value;
    return r;
  }
}

/// How one identified group is described and parametrised.
struct GroupInfo {
  std::string_view name;
  std::string_view unit;
  std::string_view meaning;
  bool log_parameter;      ///< fitted as log(value / start); else as value / scale (may be <= 0)
  std::string_view needs;  ///< what excites it (said when a log does not)
};

/// The model (5)-(6) with friction (33), a constant load, A_p, P_s and the friction curve given.
/// Identified groups: a1 = k/m, a2 = b/m, a3 = A_p/m, h2, h3, b_u (eq. (6)) and F_L.
struct Model6 {
  static constexpr std::size_t kStates = 3;
  static constexpr std::size_t kGroups = 7;

  /// Typical magnitudes of (x1 [m], x2 [m/s], x3 [Pa]): the segment states are fitted as x / scale,
  /// so that the Jacobian's columns are of one order (the covariance's rank test needs that).
  static constexpr std::array<double, kStates> kStateScale{0.01, 0.1, 1e6};
  enum Group : std::size_t { A1, A2, A3, H2, H3, BU, FL };
  static constexpr std::array<GroupInfo, kGroups> kInfo{{
      {"a1", "1/s^2", "k/m: spring over mass", true,
       "the spring needs position excursions of several mm at low frequency"},
      {"a2", "1/s", "b/m: viscous damping over mass", true,
       "damping needs velocity excitation across the band, up to the hydraulic natural frequency"},
      {"a3", "m^2/kg", "A_p/m: piston area over mass (A_p given: the mass)", true,
       "the mass needs acceleration: excitation near the hydraulic natural frequency"},
      {"h2", "Pa/m", "4 beta_e A_p / V_t: hydraulic stiffness", true,
       "the oil stiffness needs excitation up to about 0.7 of the hydraulic natural frequency"},
      {"h3", "1/s", "4 beta_e C_tl / V_t: leakage", true,
       "leakage needs a load pressure held over seconds (a longer log, a load, or the pressure column)"},
      {"b_u", "Pa/(s sqrt(Pa) mA)", "4 beta_e C_d w k_v / (V_t sqrt(rho)): valve gain", true,
       "the valve gain needs a varying current"},
      {"F_L", "N", "constant external load force", false,
       "the load needs a held pressure or the pressure column"},
  }};

  /// What the fit takes as given: A_p (the cylinder's drawing), P_s, the friction curve (33) and
  /// the area ratio alpha = A_B / A_A (1: double rod; < 1: the single rod's valve drops).
  struct Known {
    double Ap_m2 = 4.812e-4;
    double Ps_Pa = 12e6;
    sim::FrictionParams friction;
    double area_ratio = 1.0;
  };

  /// The valve's drop under the root of (6): model::valve_drop_Pa (docs/fidelity.md, "Single rod":
  /// P_s - sgn(u) P_L for a double rod, P_s - P_L extending and alpha P_s + P_L retracting for a
  /// single rod), written in T for the Jacobian; a test compares the two.
  template <class T>
  static T valve_drop(const Known& k, double sign_u, const T& P_L) {
    if (sign_u < 0.0) return T(k.area_ratio == 1.0 ? k.Ps_Pa : k.area_ratio * k.Ps_Pa) + P_L;
    return T(k.Ps_Pa) - sign_u * P_L;
  }

  /// dx/dt of (5)-(6) for the groups g and the held current u [mA]. T: double or ceres::Jet.
  template <class T>
  static void rhs(const Known& k, const T* g, const T* x, double u, T* dx) {
    using std::sqrt;
    const T v = x[1];
    const T ff = friction_force(k.friction, v);
    const T inv_m = g[A3] / k.Ap_m2;
    dx[0] = v;
    dx[1] = -g[A1] * x[0] - g[A2] * v + g[A3] * x[2] - inv_m * (g[FL] + ff);  // (5)
    const double sg = u > 0.0 ? 1.0 : (u < 0.0 ? -1.0 : 0.0);
    T drop = valve_drop(k, sg, x[2]);
    if (drop < T(1.0)) drop = T(1.0);                            // beyond P_s: no flow
    dx[2] = -g[H2] * v - g[H3] * x[2] + g[BU] * sqrt(drop) * u;  // (6)
  }

  /// The groups of a physical plant (with its constant load).
  [[nodiscard]] static std::array<double, kGroups> groups_of(const model::PlantParams& p, double load_N);
  /// A plant whose groups are g: m, k, b, beta_e, C_il, C_el, k_v from g; A_p, P_s, V_t, C_d, w,
  /// rho and the ratio C_il : C_el kept from `base`.
  [[nodiscard]] static model::PlantParams plant_of(const std::array<double, kGroups>& g,
                                                   const model::PlantParams& base);
  /// Hydraulic natural frequency sqrt(a1 + a3 h2) [rad/s] (sets the RK4 step).
  [[nodiscard]] static double natural_frequency_rad_s(const std::array<double, kGroups>& g) {
    return std::sqrt(g[A1] + g[A3] * g[H2]);
  }
  [[nodiscard]] static double natural_frequency_rad_s(const Known&, const std::array<double, kGroups>& g) {
    return natural_frequency_rad_s(g);
  }

  // ---- what the generic output-error fit (src/identify/output_error.hpp) asks of a model
  /// The input of the RK4: the logged current, held over each interval.
  [[nodiscard]] static bool linear_input(const Known&) { return false; }
  /// The pressure outputs compared with the log: P_L where logged.
  [[nodiscard]] static std::size_t pressure_channels(const AxisLog& log) { return log.has_pressure() ? 1 : 0; }
  [[nodiscard]] static const std::vector<double>& pressure_column(const AxisLog& log, std::size_t) {
    return log.load_pressure_Pa;
  }
  [[nodiscard]] static const char* pressure_column_name(std::size_t) { return kLogPressure; }
  template <class T>
  static T pressure_output(const T* x, std::size_t) {
    return x[2];
  }
  /// A segment's starting state (SI) read off the smoothed log: x, dx/dt, d2x/dt2 and the smoothed
  /// pressure channels (nullptr: not logged; P_L then from the force balance (5) with the groups g).
  [[nodiscard]] static std::array<double, kStates> state_from_log(const Known& known,
                                                                  const std::array<double, kGroups>& g, double x,
                                                                  double v, double a, const double* p);
  /// The bounds of the fitted segment states (SI): P_L within +-0.98 P_s; false: unbounded.
  static bool state_bounds(const Known& k, std::size_t i, double& lo, double& hi) {
    if (i != 2) return false;
    lo = -0.98 * k.Ps_Pa;
    hi = 0.98 * k.Ps_Pa;
    return true;
  }
};

/// The plant model the fit identifies: (6) (one load pressure, ideal spool) or the two-chamber
/// model (x, v, p_A, p_B; include/ehs/identify/model_two_chamber.hpp).
enum class FitModel { LoadPressure, TwoChamber };

/// Settings of the fit (docs/identification.md), described once: the CLI's options of `ehs identify`
/// (--segment-s, ...), ehs.identify's keywords and the table in docs/identification.md come from here.
struct FitOptions {
  double segment_s = 0.5;               ///< multiple-shooting segment length [s] (0.2-1 s)
  double huber_delta = 3.0;             ///< Huber threshold in units of the residual's noise level
  double max_step_omega = 0.4;          ///< RK4 sub-step h with omega_n h <= this
  int max_iterations = 60;              ///< Levenberg-Marquardt iterations
  double bound_factor = 4.0;            ///< log groups within [start / f, start * f]
  double max_relative_std_error = 0.2;  ///< a group less well determined than this: not identified
  int savgol_half_width = 10;           ///< equation error: Savitzky-Golay half window [samples]
  bool equation_error_start = true;     ///< false: start from the nominal groups
  double validation_fraction = 0.0;     ///< share of the log (its end) held out of the fit, for validation
  FitModel model = FitModel::LoadPressure;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.choice(self.model,
             {"model", "-",
              "the model fitted: 6 (eq. (6), one load pressure) or two_chamber (x, v, p_A, p_B; needs the "
              "pressure_A_Pa and pressure_B_Pa columns)"},
             Choices<FitModel>{{{"6", FitModel::LoadPressure}, {"two_chamber", FitModel::TwoChamber}}});
    v.number(self.segment_s, {"segment_s", "s", "multiple-shooting segment length (also the validation's free-run horizon)"},
             closed(0.05, 5.0));
    v.number(self.huber_delta, {"huber_delta", "-", "Huber threshold in noise levels of the residual"}, positive());
    v.number(self.max_step_omega, {"max_step_omega", "-", "RK4 sub-step h with omega_n h <= this"}, half_open(0.0, 1.0));
    v.integer(self.max_iterations, {"max_iterations", "-", "Levenberg-Marquardt iterations per pass"}, closed(1, 1000));
    v.number(self.bound_factor, {"bound_factor", "-", "log groups are bounded to [start / f, start * f]"},
             greater_than(1.0));
    v.number(self.max_relative_std_error,
             {"max_relative_std_error", "-",
              "a group with a larger relative standard error is refused as not identified"},
             positive());
    v.integer(self.savgol_half_width,
              {"savgol_half_width", "-", "half window of the equation error's Savitzky-Golay filter [samples]"},
              closed(2, 200));
    v.flag(self.equation_error_start,
           {"equation_error_start", "-", "try the equation error's starting values beside the nominal ones"});
    v.number(self.validation_fraction,
             {"validation_fraction", "-",
              "share of the log's rows, at its end, held out of the fit and used only to validate it (0: none)"},
             closed(0.0, 0.5, "the held-out part at least segment_s long"));
  }
  /// The field rules above ("identify.KEY: must be RULE (got VALUE)").
  [[nodiscard]] std::string validate() const;
};

/// How well the identified model's simulated position matches a held-out part of the log
/// (FitOptions::validation_fraction): the log's last rows, cut into windows of segment_s; each
/// window's model run starts from the state read off the smoothed log at its first row (x, dx/dt
/// from the Savitzky-Golay filter; P_L from the pressure column or, without it, from the force
/// balance) and runs free under the logged current. None of these rows is seen by the fit.
struct Validation {
  std::size_t first_row = 0, rows = 0, windows = 0;
  double t_begin_s = 0.0, t_end_s = 0.0, horizon_s = 0.0;
  double position_rms_m = 0.0, position_max_abs_m = 0.0;
  double pressure_rms_Pa = 0.0, pressure_max_abs_Pa = 0.0;  ///< 0 without the pressure column
  /// The same windows run with the nominal groups (the scenario's plant before identification).
  double nominal_position_rms_m = 0.0, nominal_position_max_abs_m = 0.0;
  std::vector<double> simulated_position_m;                 ///< per held-out row
  std::vector<std::vector<double>> simulated_pressures_Pa;  ///< per pressure channel, per held-out row
};

/// One identified group.
struct GroupEstimate {
  std::string name, unit, meaning;
  double start = 0.0;  ///< starting value (equation error or nominal)
  double value = 0.0;
  double std_error = 0.0;      ///< in the group's unit (first order through the log for log groups)
  double rel_std_error = 0.0;  ///< std_error / |value|
  double ci95_lo = 0.0, ci95_hi = 0.0;
  double param_std = 0.0;  ///< std of the fitted parameter (log groups: of log(value))
  bool fixed = false;      ///< a log group whose nominal is 0 (no spring: k = 0): given as 0, not fitted
};

struct ResidualStats {
  std::size_t samples = 0;
  double rms = 0.0, max_abs = 0.0, noise_level = 0.0;  ///< physical units; noise_level: the normalisation
};

struct FitResult {
  std::vector<GroupEstimate> groups;
  std::vector<std::vector<double>> correlation;  ///< of the fitted parameters
  std::vector<std::vector<double>> covariance;   ///< of the fitted parameters (log for log groups)
  ResidualStats position, pressure;              ///< pressure.samples = 0 if not logged
  std::string start_source;                      ///< "equation error" or "nominal"
  std::size_t segments = 0, rk4_substeps = 0, iterations = 0;
  double initial_cost = 0.0, final_cost = 0.0, variance_factor = 1.0;
  double solve_time_s = 0.0;
  std::string termination;  ///< Ceres' message
  /// The first sample of every segment.
  std::vector<std::size_t> segment_begin;
  /// The identified model over each segment from its fitted start state, per fitted row: what the
  /// output error compared with the log (position, and each logged pressure channel).
  std::vector<double> simulated_position_m;
  std::vector<std::vector<double>> simulated_pressures_Pa;
  std::vector<std::string> pressure_columns;  ///< the log's columns of those channels
  std::size_t fit_rows = 0;  ///< rows [0, fit_rows) of the log were fitted
  Validation validation;     ///< rows = 0: no part held out
};

/// Refused logs and unidentifiable groups: the message names the line and column or the group.
class IdentifyError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Fits Model6 to the log (its first 1 - validation_fraction of the rows) and validates the
/// estimate on the rest. `nominal` gives the fallback start; `known` the given quantities.
/// Throws IdentifyError for a log that cannot identify a group (naming it and why).
[[nodiscard]] FitResult fit_model6(const AxisLog& log, const Model6::Known& known,
                                   const std::array<double, Model6::kGroups>& nominal,
                                   const FitOptions& o = {});

/// Equation-error starting values (needs the pressure column); false if not available or implausible
/// (outside [nominal / 4, nominal * 4]); `why` says why.
bool equation_error_start(const AxisLog& log, const Model6::Known& known,
                          const std::array<double, Model6::kGroups>& nominal, int half_width,
                          std::array<double, Model6::kGroups>& out, std::string& why);

/// Savitzky-Golay (cubic) smoothing and derivatives at each sample of a (nearly) uniformly sampled
/// signal; ends use the nearest full window. d[0] = value, d[1] = first, d[2] = second derivative.
[[nodiscard]] std::array<std::vector<double>, 3> savitzky_golay(const std::vector<double>& y, double dt_s,
                                                                int half_width);

}  // namespace ehs::identify

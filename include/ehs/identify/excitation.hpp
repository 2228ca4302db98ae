// SPDX-License-Identifier: BSD-3-Clause
// The excitation experiment of an identification (docs/identification.md): a chirp or multisine
// on the valve current, superposed on a slow proportional position loop that keeps the piston
// near a set point inside the stroke:
//
//   u_k = SAT( K_p (x_set - y_k) + fade(t_k) e(t_k) ),
//   chirp:     e(t) = A sin(2 pi f0 T (r^(t/T) - 1) / ln r),  r = f1 / f0 (exponential sweep f0 -> f1)
//   multisine: e(t) = A sum_i sin(2 pi f_i t + phi_i) / peak,  f_i = harmonics of f0 nearest to
//              log-spaced frequencies in [f0, f1] (periodic in 1/f0), Schroeder phases
//              phi_i = -pi i (i - 1) / n, scaled by its peak over one period to the amplitude A
//   prbs:      e(t) = +-A, the output bit of a maximal-length n-bit linear feedback shift register
//              (Fibonacci, XOR of its taps; initial state prbs_seed), clocked every prbs_clock_s
//              (period (2^n - 1) clocks; its power is flat to within 3 dB up to about 0.44 / clock)
//   fade(t) = min(1, t / fade_s)
//
// velocity_ramps (the friction curve): the set point itself moves at constant velocity, a
// sequence of plateaus v_1 < ... < v_N (log-spaced in [ramp_speed_min, ramp_speed_max]), each
// from -travel to +travel about setpoint_m and back at -v_i, with a hold of ramp_hold_s at each end;
// u = K_r (x_set(t) - y) + k_ff dx_set/dt with the ramp gain K_r and the nominal plant's velocity
// feed-forward k_ff = h2 / (b_u sqrt(P_s)) [mA per m/s]. fit_friction() fits (33) to the force
// balance of the plateaus.
//
// The settings are the [excitation] table of a scenario file (described below, once). On the
// simulator the experiment runs the scenario's sampled loop (its true plant, ADC, noise, valve
// drive) and records the log a rig would: time_s, current_mA, position_m (the ADC reading) and,
// optionally, load_pressure_Pa through the scenario's pressure sensor.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ehs/identify/fit.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/model/describe.hpp"
#include "ehs/rt/axis_controller.hpp"

namespace ehs::identify {

enum class ExcitationSignal { Chirp, Multisine, Prbs, VelocityRamps };

struct ExcitationSettings {
  ExcitationSignal signal = ExcitationSignal::Chirp;
  double amplitude_mA = 3.0;
  double f_start_Hz = 1.0;
  double f_end_Hz = 150.0;
  int tones = 40;
  double duration_s = 20.0;
  double fade_s = 0.2;
  double position_gain_mA_per_m = 300.0;
  double setpoint_m = 0.0;
  bool log_pressure = true;
  bool log_chamber_pressures = false;
  double prbs_clock_s = 0.002;
  int prbs_register_bits = 11;
  int prbs_seed = 1;
  double ramp_speed_min_m_per_s = 0.005;
  double ramp_speed_max_m_per_s = 0.15;
  int ramp_plateaus = 8;
  double ramp_travel_m = 0.012;
  double ramp_hold_s = 0.3;
  double ramp_position_gain_mA_per_m = 3000.0;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.choice(self.signal,
             {"signal", "-",
              "excitation on the valve current: exponential chirp, Schroeder multisine, PRBS, or constant-velocity "
              "ramps of the set point (the friction curve)"},
             Choices<ExcitationSignal>{{{"chirp", ExcitationSignal::Chirp},
                                        {"multisine", ExcitationSignal::Multisine},
                                        {"prbs", ExcitationSignal::Prbs},
                                        {"velocity_ramps", ExcitationSignal::VelocityRamps}}});
    v.number(self.amplitude_mA,
             {"amplitude_mA", "mA", "peak current of the excitation (about 5-30 % of the rated current)"},
             positive());
    v.number(self.f_start_Hz, {"f_start_Hz", "Hz", "lowest frequency of the band"}, positive("< f_end_Hz"));
    v.number(self.f_end_Hz,
             {"f_end_Hz", "Hz",
              "highest frequency of the band (up to about 0.7 of the hydraulic natural frequency)"},
             positive("> f_start_Hz, < half the sample rate"));
    v.integer(self.tones, {"tones", "-", "number of tones of the multisine"}, closed(1, 1000));
    v.number(self.duration_s, {"duration_s", "s", "length of the experiment (velocity_ramps: set by the plateaus, not used)"},
             half_open(0.0, 3600.0));
    v.number(self.fade_s, {"fade_s", "s", "the excitation's amplitude rises linearly from 0 over this time"},
             non_negative());
    v.number(self.position_gain_mA_per_m,
             {"position_gain_mA_per_m", "mA/m",
              "gain K_p of the slow proportional position loop that keeps the piston in the stroke"},
             non_negative());
    v.number(self.setpoint_m, {"setpoint_m", "m", "set point of the position loop"}, finite("inside the stroke"));
    v.flag(self.log_pressure, {"log_pressure", "-", "the log has the load pressure (through sensors.pressure)"});
    v.flag(self.log_chamber_pressures,
           {"log_chamber_pressures", "-",
            "the log has p_A and p_B (pressure_A_Pa, pressure_B_Pa through sensors.pressure; true_plant.model = "
            "two_chamber only): what identify --model two_chamber needs"});
    v.number(self.prbs_clock_s,
             {"prbs_clock_s", "s", "prbs: clock period of the shift register (flat band up to about 0.44 / clock)"},
             positive(">= the sample time"));
    v.integer(self.prbs_register_bits,
              {"prbs_register_bits", "-", "prbs: register length n (maximal length: period 2^n - 1 clocks)"},
              closed(2, 24));
    v.integer(self.prbs_seed, {"prbs_seed", "-", "prbs: initial register state (the sequence's seed)"},
              closed(1, 16777215, "< 2^prbs_register_bits"));
    v.number(self.ramp_speed_min_m_per_s,
             {"ramp_speed_min_m_per_s", "m/s", "velocity_ramps: slowest plateau"}, positive("< ramp_speed_max_m_per_s"));
    v.number(self.ramp_speed_max_m_per_s,
             {"ramp_speed_max_m_per_s", "m/s", "velocity_ramps: fastest plateau"}, positive());
    v.integer(self.ramp_plateaus, {"ramp_plateaus", "-", "velocity_ramps: number of speeds (log-spaced), each both ways"},
              closed(2, 100));
    v.number(self.ramp_travel_m,
             {"ramp_travel_m", "m", "velocity_ramps: each ramp runs from setpoint - travel to setpoint + travel"},
             positive("|setpoint| + travel inside half the stroke"));
    v.number(self.ramp_hold_s, {"ramp_hold_s", "s", "velocity_ramps: hold at each end of a ramp"}, non_negative());
    v.number(self.ramp_position_gain_mA_per_m,
             {"ramp_position_gain_mA_per_m", "mA/m", "velocity_ramps: gain of the position loop that tracks the ramps"},
             positive());
  }
  /// Field rules and the cross-field rules (band order, Nyquist, stroke) for sample time Ts.
  [[nodiscard]] std::string validate(double sample_time_s, double stroke_m,
                                     std::string_view prefix = "excitation.") const;
};

/// A maximal-length linear feedback shift register (Fibonacci): bits() taps, state in [1, 2^n - 1].
class Prbs {
 public:
  Prbs(int register_bits, std::uint32_t seed);
  /// The next output bit (the register's last stage), then one shift.
  bool next() noexcept;
  [[nodiscard]] std::uint32_t state() const noexcept { return state_; }

 private:
  std::uint32_t state_, taps_, mask_;
  int n_;
};

/// One constant-velocity phase of the velocity_ramps set point: x_set(t) = x0 + v (t - t0) on [t0, t1).
struct RampPhase {
  double t0_s, t1_s, x0_m, v_m_per_s;
};
/// The ramps' set point schedule: a first move to setpoint - travel (at the fastest speed), then
/// per plateau speed (ascending) a ramp up, a hold, a ramp down, a hold. Holds have v = 0.
[[nodiscard]] std::vector<RampPhase> ramp_schedule(const ExcitationSettings& e);

/// The excitation e(t) [mA] (with its fade), without the position loop; prepared once (the
/// multisine's tones and peak, the PRBS sequence over the duration, the ramps' schedule).
/// velocity_ramps: e(t) is the velocity feed-forward k_ff dx_set/dt, and setpoint_m(t) moves.
class ExcitationGenerator {
 public:
  explicit ExcitationGenerator(const ExcitationSettings& e, double feedforward_mA_per_m_per_s = 0.0);
  [[nodiscard]] double current_mA(double t_s) const noexcept;
  [[nodiscard]] double setpoint_m(double t_s) const noexcept;
  /// The length of the experiment: duration_s, or the ramps' schedule.
  [[nodiscard]] double duration_s() const noexcept { return duration_; }

 private:
  [[nodiscard]] double raw(double t_s) const noexcept;
  [[nodiscard]] const RampPhase* phase_at(double t_s) const noexcept;
  ExcitationSettings e_;
  std::vector<double> f_Hz_, phase_;
  std::vector<signed char> prbs_;  ///< +-1 per clock
  std::vector<RampPhase> ramps_;
  double scale_ = 1.0, kff_ = 0.0, duration_ = 0.0;
};

/// The experiment's controller: u = K_p (x_set - y) + e(t), saturated at the rated current.
/// Rejects a non-finite or out-of-stroke sample (current 0 for it).
class ExcitationController final : public rt::AxisController {
 public:
  ExcitationController(const ExcitationSettings& e, double sample_time_s, double rated_current_mA,
                       double stroke_m, double feedforward_mA_per_m_per_s = 0.0);
  rt::Status step(const rt::AxisInput& in, rt::AxisOutput& out) noexcept override;
  void reset() noexcept override {}
  [[nodiscard]] double sample_time_s() const noexcept override { return ts_; }

 private:
  ExcitationSettings e_;
  ExcitationGenerator gen_;
  double ts_, rated_, stroke_;
};

/// The [excitation] table of the scenario file at `path` (defaults where absent) with the
/// overrides whose key starts with "excitation." applied; the others are the scenario's and are
/// returned in `scenario_overrides`. Throws scenario::ScenarioError naming the key and the rule.
[[nodiscard]] ExcitationSettings load_excitation(const std::string& path,
                                                 const std::vector<scenario::Override>& overrides,
                                                 std::vector<scenario::Override>& scenario_overrides);
[[nodiscard]] ExcitationSettings parse_excitation(const std::string& toml_text, const std::string& origin,
                                                  const std::vector<scenario::Override>& overrides,
                                                  std::vector<scenario::Override>& scenario_overrides);

struct ExcitationRun {
  AxisLog log;                                ///< what the rig records
  std::vector<double> x1_true_m, x3_true_Pa;  ///< the simulator's true states (for tests and figures)
  std::string message;                        ///< why the run stopped early (empty: completed)
  bool completed = true;
};

/// Runs the experiment on the scenario's simulated axis (sim.mode is taken as sampled; the plant
/// starts at rest at the set point, holding its load). Throws scenario::ScenarioError on bad settings.
[[nodiscard]] ExcitationRun run_excitation(const scenario::Scenario& s, const ExcitationSettings& e);

/// The nominal plant's velocity feed-forward h2 / (b_u sqrt(P_s)) [mA per m/s] of the ramps.
[[nodiscard]] double ramp_feedforward_mA_per_m_per_s(const scenario::Scenario& s);

/// The current profile for a PLC: time_s, excitation_mA (the excitation alone, at Ts), setpoint_m.
[[nodiscard]] std::string excitation_profile_csv(const ExcitationSettings& e, double sample_time_s,
                                                 double feedforward_mA_per_m_per_s = 0.0);

/// The same as a C99 header for a PLC project: the excitation current per sample as a static const
/// float array, with the sample time, the count, the position loop's gain and set point (the PLC
/// applies u_k = K_p (x_set - y_k) + ehs_excitation_mA[k], saturated at its rated current).
/// velocity_ramps: also the set point per sample (ehs_excitation_setpoint_m[]) and the ramp gain.
[[nodiscard]] std::string excitation_profile_header(const ExcitationSettings& e, double sample_time_s,
                                                    const std::string& origin,
                                                    double feedforward_mA_per_m_per_s = 0.0);

/// Markdown table of the [excitation] keys (docs/identification.md has it; a test compares).
[[nodiscard]] std::string excitation_keys_markdown();

/// The friction curve (33) fitted to a velocity_ramps log (docs/identification.md): per plateau
/// (the middle of each ramp: settle_fraction of it dropped at each end, the transient at the start,
/// the same at the end so that the window is centred on the set point) the mean load pressure P and the velocity v
/// (slope of a line through the position); the force balance at constant velocity
///   A_p P_j = k x_j + F_L + (b + f_v) v_j + tanh(s v_j) (F_c + (F_s - F_c) exp(-(v_j / c_s)^2))
/// with A_p, k, b and the tanh slope s given (the scenario), fitted for F_L, f_v, F_c, F_s, c_s
/// (Ceres, standard errors from its covariance). Needs the pressure column. At a gentle tanh slope
/// (s max|v| < 0.5) F_c acts as viscous friction and is taken as given (fc_given).
struct FrictionFit {
  sim::FrictionParams friction;  ///< the estimate (tanh slope as given)
  double load_N = 0.0;
  double fv_se = 0.0, fc_se = 0.0, fs_se = 0.0, cs_se = 0.0, load_se = 0.0;  ///< standard errors
  struct Plateau {
    double t0_s, t1_s, v_m_per_s, force_N, model_force_N;
  };
  std::vector<Plateau> plateaus;
  double rms_force_N = 0.0;
  bool fc_given = false;  ///< tanh slope * max |v| < 0.5: F_c is the scenario's, not fitted (see fit_friction)
};
[[nodiscard]] FrictionFit fit_friction(const AxisLog& log, const ExcitationSettings& ramps, const scenario::Scenario& s,
                                       double settle_fraction = 0.3);
[[nodiscard]] std::string friction_json(const FrictionFit& f, const std::string& origin);
/// friction.toml: the estimate as a [friction] table for a scenario file.
[[nodiscard]] std::string friction_toml(const FrictionFit& f, const std::string& origin);

}  // namespace ehs::identify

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
//   fade(t) = min(1, t / fade_s)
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

enum class ExcitationSignal { Chirp, Multisine };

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

  template <class V>
  void describe(V& v) {
    using namespace param;
    v.choice(signal,
             {"signal", "-", "excitation on the valve current: exponential chirp or Schroeder multisine"},
             Choices<ExcitationSignal>{
                 {{"chirp", ExcitationSignal::Chirp}, {"multisine", ExcitationSignal::Multisine}}});
    v.number(amplitude_mA,
             {"amplitude_mA", "mA", "peak current of the excitation (about 5-30 % of the rated current)"},
             positive());
    v.number(f_start_Hz, {"f_start_Hz", "Hz", "lowest frequency of the band"}, positive("< f_end_Hz"));
    v.number(f_end_Hz,
             {"f_end_Hz", "Hz",
              "highest frequency of the band (up to about 0.7 of the hydraulic natural frequency)"},
             positive("> f_start_Hz, < half the sample rate"));
    v.integer(tones, {"tones", "-", "number of tones of the multisine"}, closed(1, 1000));
    v.number(duration_s, {"duration_s", "s", "length of the experiment"}, half_open(0.0, 3600.0));
    v.number(fade_s, {"fade_s", "s", "the excitation's amplitude rises linearly from 0 over this time"},
             non_negative());
    v.number(position_gain_mA_per_m,
             {"position_gain_mA_per_m", "mA/m",
              "gain K_p of the slow proportional position loop that keeps the piston in the stroke"},
             non_negative());
    v.number(setpoint_m, {"setpoint_m", "m", "set point of the position loop"}, finite("inside the stroke"));
    v.flag(log_pressure, {"log_pressure", "-", "the log has the load pressure (through sensors.pressure)"});
  }
  /// Field rules and the cross-field rules (band order, Nyquist, stroke) for sample time Ts.
  [[nodiscard]] std::string validate(double sample_time_s, double stroke_m,
                                     std::string_view prefix = "excitation.") const;
};

/// The excitation e(t) [mA] (with its fade), without the position loop; prepared once (the
/// multisine's tones and peak).
class ExcitationGenerator {
 public:
  explicit ExcitationGenerator(const ExcitationSettings& e);
  [[nodiscard]] double current_mA(double t_s) const noexcept;

 private:
  [[nodiscard]] double raw(double t_s) const noexcept;
  ExcitationSettings e_;
  std::vector<double> f_Hz_, phase_;
  double scale_ = 1.0;
};

/// The experiment's controller: u = K_p (x_set - y) + e(t), saturated at the rated current.
/// Rejects a non-finite or out-of-stroke sample (current 0 for it).
class ExcitationController final : public rt::AxisController {
 public:
  ExcitationController(const ExcitationSettings& e, double sample_time_s, double rated_current_mA,
                       double stroke_m);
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

/// The current profile for a PLC: time_s, excitation_mA (the excitation alone, at Ts).
[[nodiscard]] std::string excitation_profile_csv(const ExcitationSettings& e, double sample_time_s);

/// The same as a C99 header for a PLC project: the excitation current per sample as a static const
/// float array, with the sample time, the count, the position loop's gain and set point (the PLC
/// applies u_k = K_p (x_set - y_k) + ehs_excitation_mA[k], saturated at its rated current).
[[nodiscard]] std::string excitation_profile_header(const ExcitationSettings& e, double sample_time_s,
                                                    const std::string& origin);

/// Markdown table of the [excitation] keys (docs/identification.md has it; a test compares).
[[nodiscard]] std::string excitation_keys_markdown();

}  // namespace ehs::identify

// SPDX-License-Identifier: BSD-3-Clause
// Pre-flight check of the sampled proposed loop (HGESO + (55) at Ts), docs/design-tools.md.
//
// The one-sample map of the closed loop
//   s_k = (x(t_k) [, spool], z_hat_k, c_k, c_k-1, ...)  ->  s_k+1
// (true plant (5)-(6), (33) integrated over one period under the held current, the measurement
// y = x1, the discrete observer's prediction with the controller's last command and its
// correction, the law (55) with its k_d bound (13) on the estimate predicted law_lead_samples
// ahead, and a delay line for the command) is linearised by central differences around the
// simulated trajectory of the scenario itself (rt::HgesoBacksteppingController in
// sim::simulate_sampled). The largest spectral radius of the Jacobians over the trajectory
// screens the design: > 1 means the sampled loop is locally unstable somewhere on the path.
//
// The linearised map leaves out what is not differentiable: ADC and DAC quantisation, sensor
// noise and the saturation (the current needed is reported against the rated current instead).
// The observer and the law are evaluated with the same formulas as the real-time core
// (rt::discretise_observer, the gains of rt::DiscreteHgeso, rt::backstepping_law, the bound
// HgesoControllerParams::kd_bound_rad_s), the plant with sim::TruePlant's right-hand side.
#pragma once

#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/sim/recorder.hpp"
#include "ehs/sim/sampled_loop.hpp"

namespace ehs::analysis {

enum class CheckVerdict { Stable, Marginal, Unstable };
[[nodiscard]] const char* verdict_name(CheckVerdict v) noexcept;

struct SampledCheckOptions {
  std::size_t points = 200;          ///< trajectory windows linearised (evenly spread)
  std::size_t window = 1;            ///< samples per window: radius of the product of their Jacobians (1 = frozen time)
  std::size_t margin_points = 40;    ///< of which this many are used for the margins
  double relative_step = 1e-6;       ///< central-difference step, relative to each state's typical size
  double marginal_radius = 0.97;     ///< radius in [this, 1): marginal
  double min_delay_margin_samples = 0.25;  ///< a smaller delay margin is marginal
  double min_gain_margin = 1.25;     ///< b_u may change by this factor either way, else marginal
  bool margins = true;               ///< compute the delay and gain margins
  /// Linearise along the reference (x1 = r, x2 = r', the pressure and current that make the true
  /// plant follow it exactly, the observer at the true normal-form state) or along the simulated
  /// trajectory (which, for a bad design, is already the limit cycle or the divergence).
  bool along_reference = true;
  /// Simulate the scenario too (trajectory_completed, steady_peak_error_m, current); along the
  /// reference the radius does not need it.
  bool simulate = true;
  /// Wall-time budget of the whole check [s] (inf = none); spent: CheckBudgetSpent is thrown.
  double max_wall_time_s = std::numeric_limits<double>::infinity();
};

/// A check (or a worst-case search) that spent its wall-time budget (SampledCheckOptions::
/// max_wall_time_s; the scenario's sim.max_wall_time_s in studies::check_scenario). `ehs check`: exit 3.
class CheckBudgetSpent : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Delay margins are searched up to this many sample periods beyond the configured delay.
inline constexpr double kMaxDelayMarginSamples = 4.0;
/// Gain margins are searched in [1/kMaxGainMargin, kMaxGainMargin].
inline constexpr double kMaxGainMargin = 20.0;

struct SampledCheckReport {
  CheckVerdict verdict = CheckVerdict::Stable;
  std::vector<std::string> reasons;       ///< why marginal / unstable (empty when stable)
  std::vector<std::string> broken_rules;  ///< settings rules broken at Ts (each with the numbers)
  bool trajectory_completed = true;       ///< the simulated trajectory reached the end
  std::string trajectory_message;         ///< why it stopped, if it did
  double max_spectral_radius = 0.0;       ///< over the linearised points
  double time_of_max_s = 0.0;
  double median_spectral_radius = 0.0;
  std::vector<double> times_s, radii;     ///< the radius along the trajectory
  double delay_margin_s = 0.0;            ///< extra command delay (beyond the configured one) until radius >= 1
  double gain_margin_low = 0.0;           ///< smallest factor on the plant's b_u with radius < 1 (1 if none)
  double gain_margin_high = 0.0;          ///< largest factor on the plant's b_u with radius < 1
  double max_current_mA = 0.0;            ///< max |u| after the first tenth: simulated, or along the reference if larger
  double rated_current_mA = 0.0;
  std::size_t saturated_samples = 0;
  double kd_bound_rad_s = 0.0;
  double sample_time_s = 0.0;
  double steady_peak_error_m = 0.0;       ///< of the simulated trajectory (for reference)
};

/// Radius of the one-sample map's Jacobian at trajectory points, for a plant gain factor and an
/// extra delay; the building block of check_sampled_loop (exposed for tests and sweeps).
class SampledLoopLinearisation {
 public:
  /// Simulates the trajectory (throws std::invalid_argument on invalid settings).
  SampledLoopLinearisation(const rt::HgesoControllerParams& p, const sim::SampledLoopSpec& spec,
                           bool along_reference = true, bool simulate = true);
  /// With the trajectory of a run already simulated with exactly these settings.
  SampledLoopLinearisation(const rt::HgesoControllerParams& p, const sim::SampledLoopSpec& spec, sim::RunResult run,
                           bool along_reference = true);
  /// The points linearised at: the reference trajectory or the simulated one.
  [[nodiscard]] const std::vector<sim::TraceRow>& points() const noexcept { return pts_; }

  [[nodiscard]] const sim::RunResult& trajectory() const noexcept { return run_; }
  /// Number of usable trajectory samples (those that have a successor).
  [[nodiscard]] std::size_t usable_samples() const noexcept;
  /// Spectral radius of the Jacobian at trajectory sample k, with the plant's b_u scaled by
  /// gain_factor and the command delayed by delay_s in total (the configured delay is
  /// (computation_delay + delay_samples) Ts).
  [[nodiscard]] double spectral_radius(std::size_t k, double gain_factor, double delay_s,
                                       double relative_step = 1e-6) const;
  /// Growth per sample over the window k .. k + window - 1: rho(J_{k+W-1} ... J_k)^(1/W). A
  /// frozen-time radius above 1 at one sample (a velocity or current reversal) is not yet
  /// instability; the product over a window is what the perturbation actually does.
  [[nodiscard]] double window_radius(std::size_t k, std::size_t window, double gain_factor, double delay_s,
                                     double relative_step = 1e-6) const;
  /// The one-sample map itself from trajectory sample k (no perturbation): the next plant state
  /// and observer estimate, for the consistency test against the simulation.
  [[nodiscard]] std::vector<double> map_from_trajectory(std::size_t k) const;
  /// The state vector at trajectory sample k (same layout as map_from_trajectory).
  [[nodiscard]] std::vector<double> state_at(std::size_t k) const;
  [[nodiscard]] double base_delay_s() const noexcept;
  [[nodiscard]] double sample_time_s() const noexcept { return p_.axis.sample_time_s; }

 private:
  /// Whole samples between the controller and the valve: computation delay + sim.delay_samples.
  [[nodiscard]] std::size_t delay_samples() const noexcept;
  struct Layout;
  [[nodiscard]] std::vector<double> map(const std::vector<double>& s, double t_k, double gain_factor,
                                        double delay_s) const;
  [[nodiscard]] std::vector<double> state_at(std::size_t k, double delay_s) const;
  [[nodiscard]] std::vector<double> scales(double delay_s) const;
  void prepare(bool along_reference);
  [[nodiscard]] std::vector<double> jacobian(std::size_t k, double gain_factor, double delay_s,
                                             double relative_step) const;  ///< scaled, column-major

  rt::HgesoControllerParams p_;
  sim::SampledLoopSpec spec_;
  sim::RunResult run_;
  std::vector<sim::TraceRow> pts_;
  std::vector<double> commands_;  ///< c_k: the controller's (saturated) command at sample k
  std::vector<double> spool_i_;   ///< not recorded by the simulator: re-integrated (see .cpp)
  model::Coefficients c_;         ///< the controller's (nominal) coefficients
  rt::DiscreteObserverModel obs_, lead_;  ///< Phi, Gamma over Ts and over law_lead_samples Ts
  std::array<double, 4> Lc_{};    ///< the observer gains rt::DiscreteHgeso uses
};

/// The full check: trajectory, radius over it, margins, current, rules, verdict.
[[nodiscard]] SampledCheckReport check_sampled_loop(const rt::HgesoControllerParams& p,
                                                    const sim::SampledLoopSpec& spec,
                                                    const SampledCheckOptions& o = {});
/// The same on the trajectory of a run already simulated with exactly these settings.
[[nodiscard]] SampledCheckReport check_sampled_loop(const rt::HgesoControllerParams& p,
                                                    const sim::SampledLoopSpec& spec, const sim::RunResult& run,
                                                    const SampledCheckOptions& o = {});

/// Settings rules the design breaks at Ts (empty if none), each with its numbers.
[[nodiscard]] std::vector<std::string> sampled_rules(const rt::HgesoControllerParams& p,
                                                     const sim::SampledLoopSpec& spec);

}  // namespace ehs::analysis

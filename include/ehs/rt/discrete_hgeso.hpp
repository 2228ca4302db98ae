// SPDX-License-Identifier: BSD-3-Clause
// Discrete HGESO: the observer (38) for a sampled loop, in current-estimator form
// (Miklosovic, Radke and Gao, "Discrete implementation and generalization of the extended state
// observer", ACC 2006).
//
// alpha(z) of (9) is linear in z, so the linear part of (38) is
//   A = A_a + e3 [-a1 h3, -(a1 + a2 h3 + a3 h2), -(a2 + h3), 0]
// (A_a the integrator chain z1' = z2, z2' = z3, z3' = z4), and its zero-order-hold
// discretisation at Ts is exact:
//   Phi = expm(A Ts),  Gamma = int_0^Ts expm(A s) ds e3    (one augmented 5x5 exponential)
// The hydraulic mode (~1640 rad/s, 1.6 rad per sample at 1 ms) makes an Euler or series
// approximation useless; Phi and Gamma are computed once at setup.
// The nonlinear term beta(z_hat, u) u of (36) enters as a held input: the DAC holds u over the
// period and beta is evaluated at the previous corrected estimate:
//   prediction   z_pred = Phi z + Gamma beta(z, sgn u) u
//   correction   z      = z_pred + Lc (y - z_pred_1)
// The estimation error of the linear part evolves as e+ = (I - Lc C) Phi e. Lc comes from
// discrete pole placement (all four eigenvalues at exp(-omega_o Ts), Ackermann's formula on the
// pair (Phi, C Phi)), or is given by the user and validated (eigenvalues strictly inside the
// unit circle).
// Start-up (docs/paper-deviations.md): initialise(y0) sets z = (y0, 0, 0, 0) from the first good sample.
// Sampling is assumed uniform at Ts; the measured load pressure is not used by this observer.
// Setup uses Eigen (in the .cpp); the step path is plain arrays, no allocation, no exceptions.
#pragma once

#include <array>
#include <limits>
#include <string>

#include "ehs/model/normal_form.hpp"

namespace ehs::rt {

/// Settings of the discrete observer. Either a bandwidth (poles at exp(-omega_o Ts)) or, when
/// every entry of `gains` is finite, user-given current-estimator gains Lc.
/// The sample time is not a field: it is the axis's (AxisSettings::sample_time_s), passed in.
struct DiscreteHgesoParams {
  double bandwidth_rad_s = 2000.0;     ///< omega_o: all error eigenvalues at exp(-omega_o Ts)
  std::array<double, 4> gains{std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::quiet_NaN(),
                              std::numeric_limits<double>::quiet_NaN()};  ///< Lc; NaN = design

  /// True when Lc is user-given (all four finite).
  [[nodiscard]] bool gains_given() const noexcept;
  /// Empty if valid; otherwise the first problem, naming the field and the rule. Needs the
  /// nominal coefficients and Ts because given gains are checked against Phi.
  [[nodiscard]] std::string validate(const model::Coefficients& c, double sample_time_s) const;
};

/// Zero-order-hold discretisation of the observer's linear part (row-major 4x4 Phi).
struct DiscreteObserverModel {
  std::array<double, 16> Phi{};
  std::array<double, 4> Gamma{};  ///< response to a held unit input on the z3 channel
};

/// Exact ZOH discretisation of A (header comment) at Ts.
[[nodiscard]] DiscreteObserverModel discretise_observer(const model::Coefficients& c, double Ts);

/// Current-estimator gains placing all eigenvalues of (I - Lc C) Phi at the given real
/// poles (Ackermann's formula on (Phi, C Phi), computed in time-scaled coordinates).
[[nodiscard]] std::array<double, 4> place_current_estimator(const DiscreteObserverModel& m,
                                                            const std::array<double, 4>& poles,
                                                            double Ts);

/// (I - Lc C) Phi, row-major: the error dynamics of the linear part.
[[nodiscard]] std::array<double, 16> error_dynamics(const DiscreteObserverModel& m,
                                                    const std::array<double, 4>& Lc) noexcept;

class DiscreteHgeso {
 public:
  /// Throws std::invalid_argument with p.validate(c, sample_time_s) if that is not empty.
  /// lead_samples >= 0 sets the horizon of predict_ahead().
  DiscreteHgeso(const model::Coefficients& c, const DiscreteHgesoParams& p, double sample_time_s,
                double lead_samples = 0.0);

  /// z = (y0, 0, 0, 0).
  void initialise(double y0) noexcept { z_ = {y0, 0.0, 0.0, 0.0}; }
  /// Prediction over one period with u_mA held: z = Phi z + Gamma beta(z, sgn u) u.
  void predict(double u_mA) noexcept;
  /// Correction with the measurement y: z = z + Lc (y - z1).
  void correct(double y) noexcept;
  /// The estimate `lead` periods ahead (lead_samples of the constructor) with u_mA held,
  /// without changing the state: Phi(lead Ts) z + Gamma(lead Ts) beta(z, sgn u) u.
  [[nodiscard]] std::array<double, 4> predict_ahead(double u_mA) const noexcept;
  /// Prediction over an interval that is not one period (a late or an early sample), u_mA held
  /// throughout: the interval is rounded to the nearest eighth of a period, q = n + j/8, and the
  /// state is propagated n whole periods (Phi, Gamma) then j/8 of a period (the exact ZOH model
  /// at j Ts/8, precomputed for j = 1..7), re-evaluating beta at each piece; n is capped at 11.
  /// Within 0.5 .. 1.5 periods it is exactly predict(u_mA) (jitter is not modelled).
  void predict_over(double u_mA, double interval_s) noexcept;
  /// predict(u_prev_mA) then correct(y).
  void update(double y, double u_prev_mA) noexcept {
    predict(u_prev_mA);
    correct(y);
  }

  [[nodiscard]] const std::array<double, 4>& state() const noexcept { return z_; }
  /// A run-time change of parameters: `design`'s gains and model, this observer's estimate.
  void adopt_design(const DiscreteHgeso& design) noexcept {
    const std::array<double, 4> z = z_;
    *this = design;
    z_ = z;
  }
  [[nodiscard]] const std::array<double, 4>& gains() const noexcept { return Lc_; }
  [[nodiscard]] const DiscreteObserverModel& model() const noexcept { return m_; }
  [[nodiscard]] double sample_time_s() const noexcept { return Ts_; }

 private:
  model::Coefficients c_;
  DiscreteObserverModel m_;
  DiscreteObserverModel lead_;  ///< ZOH model over lead_samples * Ts
  std::array<DiscreteObserverModel, 7> eighths_{};  ///< ZOH models over j Ts / 8, j = 1..7
  void predict_with(const DiscreteObserverModel& m, double u_mA) noexcept;
  std::array<double, 4> Lc_{};
  std::array<double, 4> z_{};
  double Ts_ = 0.0;
};

}  // namespace ehs::rt

// SPDX-License-Identifier: BSD-3-Clause
// Linear active disturbance rejection control (Han; Gao, "Scaling and bandwidth-parameterization
// based controller tuning", ACC 2003) of order n = 1..3, with a discrete linear ESO in
// current-estimator form (Miklosovic, Radke and Gao, ACC 2006).
//
// Plant seen by the controller:  y^(n) = f + b0 u   (f: everything else, estimated).
// ESO state x = (y, y', .., y^(n-1), f) of dimension N = n + 1, continuous model
//   x' = A x + B b0 u,  A = N x N integrator chain, B = e_n, y = C x = x_1.
// Exact ZOH discretisation at Ts:  Phi_ij = Ts^(j-i)/(j-i)!  (j >= i),
//   Gamma_i = b0 Ts^(n+1-i)/(n+1-i)!  (i = 1..n),  Gamma_N = 0.
// Current-estimator form, per sample k (u_{k-1} = the current applied over the last period):
//   prediction  x_pred = Phi x_{k-1} + Gamma u_{k-1}
//   correction  x_k    = x_pred + Lc (y_k - x_pred_1)
// The estimation error obeys e_k = (I - Lc C) Phi e_{k-1}; Lc places all N eigenvalues at
// beta = exp(-omega_o Ts) (Ackermann on (Phi, C Phi), in time-scaled coordinates). For N = 2:
// Lc = (1 - beta^2, (1 - beta)^2 / Ts); N = 3: (1 - beta^3, 3/(2 Ts) (1 - beta)^2 (1 + beta),
// (1 - beta)^3 / Ts^2) (Miklosovic et al.; tested).
// Control law (bandwidth parameterisation: all n controller poles at -omega_c):
//   u_k = ( sum_{i=0}^{n-1} K_i (r^(i)_k - x_{k,i+1}) + r^(n)_k - x_{k,N} ) / b0,
//   K_i = C(n, i) omega_c^(n-i)       [n=1: wc; n=2: wc^2, 2wc; n=3: wc^3, 3wc^2, 3wc]
// r^(n) is the reference feedforward (a setting; off: r^(i) for i >= 1 are taken as zero).
// Start-up: the first good sample sets x = (y, 0, .., 0).
// Default b0 (ladrc_default_b0): the valve-cylinder transfer function from current to position is
// about K_q / (s (s^2/w_h^2 + 2 zeta s/w_h + 1)) with K_q = b_u sqrt(P_s)/h2 (no-load velocity per
// mA) and w_h^2 = a3 h2; its order-n asymptote is b0 = K_q w_h^(n-1):
//   n = 1: K_q,  n = 2: K_q sqrt(a3 h2),  n = 3: a3 b_u sqrt(P_s)  (the beta of (9) at P_L = 0).
// Setup uses Eigen (in the .cpp); stepping is plain arrays: no allocation, no exceptions.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/rt/sampled_controller.hpp"

namespace ehs::rt {

/// Settings of linear ADRC. b0 <= 0 (the default) means ladrc_default_b0(nominal plant, order).
/// The sample time is the axis's (AxisSettings::sample_time_s).
struct LadrcParams {
  int order = 1;                         ///< n, 1..3
  double controller_bandwidth_rad_s = 40.0;   ///< omega_c
  double observer_bandwidth_rad_s = 400.0;    ///< omega_o (discrete poles at exp(-omega_o Ts))
  double b0 = 0.0;                       ///< [m/s^n per mA]; <= 0: model default (header)
  bool reference_feedforward = true;     ///< use r', .., r^(n) of the reference

  /// Everything but the sample time (which comes from the axis settings).
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.integer(self.order, {"order", "-", "order n of linear ADRC (ESO of order n + 1)"}, closed(1, 3));
    v.number(self.controller_bandwidth_rad_s, {"controller_bandwidth_rad_s", "rad/s", "controller bandwidth omega_c"},
             positive());
    v.number(self.observer_bandwidth_rad_s, {"observer_bandwidth_rad_s", "rad/s",
                                        "ESO bandwidth omega_o (discrete poles at exp(-omega_o Ts))"}, positive());
    v.number(self.b0, {"b0", "m/s^n per mA", "input gain b0 of the ESO; <= 0 takes K_q w_h^(n-1) of the nominal plant"},
             finite("<= 0: model default"));
    v.flag(self.reference_feedforward, {"reference_feedforward", "-", "use the reference derivatives r', .., r^(n)"});
  }
  /// Empty if valid; else the first problem naming prefix + the field, the rule and the value.
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
};

/// The order-n asymptote b0 = K_q w_h^(n-1) of the nominal plant (header comment).
[[nodiscard]] double ladrc_default_b0(const model::Coefficients& c, int order) noexcept;

/// Discrete linear ESO of order N = n + 1 <= 4 in current-estimator form (header comment).
class DiscreteLinearEso {
 public:
  DiscreteLinearEso() = default;
  /// Throws std::invalid_argument if order is not 1..3, b0 or Ts not > 0, or omega_o not > 0.
  DiscreteLinearEso(int order, double sample_time_s, double b0, double observer_bandwidth_rad_s);

  void initialise(double y0) noexcept;
  void predict(double u_prev) noexcept;  ///< x = Phi x + Gamma u_prev
  void correct(double y) noexcept;       ///< x = x + Lc (y - x_1)
  /// Prediction over the actual interval dt of a late or early sample, exact for the integrator
  /// chain: Phi_ij(dt) = dt^(j-i)/(j-i)!, Gamma_i(dt) = b0 dt^(n+1-i)/(n+1-i)! (computed here, no
  /// allocation). Within 0.5 .. 1.5 periods it is exactly predict(u_prev).
  void predict_over(double u_prev, double dt) noexcept;
  /// The design of `o` (Phi, Gamma, Lc, b0), keeping this observer's state: a run-time change.
  /// Assumes the same order and Ts.
  void adopt_design(const DiscreteLinearEso& o) noexcept {
    b0_ = o.b0_;
    Phi_ = o.Phi_;
    Gamma_ = o.Gamma_;
    Lc_ = o.Lc_;
  }
  void update(double y, double u_prev) noexcept {
    predict(u_prev);
    correct(y);
  }

  [[nodiscard]] int order() const noexcept { return n_; }
  [[nodiscard]] const std::array<double, 4>& state() const noexcept { return x_; }   ///< first n+1 used
  [[nodiscard]] const std::array<double, 4>& gains() const noexcept { return Lc_; }  ///< Lc
  [[nodiscard]] const std::array<double, 16>& phi() const noexcept { return Phi_; }  ///< row-major 4x4
  [[nodiscard]] const std::array<double, 4>& gamma() const noexcept { return Gamma_; }

 private:
  int n_ = 1;
  double Ts_ = 1e-3, b0_ = 0.0;
  std::array<double, 16> Phi_{};
  std::array<double, 4> Gamma_{}, Lc_{}, x_{};
};

/// The law (header comment) on the ESO state x. Returns u (not clipped).
[[nodiscard]] double ladrc_law(int order, double omega_c, double b0, const std::array<double, 4>& x,
                               const ReferenceSample& ref, bool feedforward) noexcept;

struct LadrcControllerParams {
  AxisSettings axis{};          ///< Ts, stroke, rated current, fault policy
  model::PlantParams plant{};   ///< nominal plant, for the default b0
  LadrcParams ladrc{};
  ReferenceParams reference{};
  [[nodiscard]] std::string validate() const;
};

/// Linear ADRC as a sampled position controller, with the shared fault policy. A rejected sample:
/// the ESO only predicts with the applied (safe) current. Diagnostics: the ESO state
/// (y, y', .., f) of dimension n + 1 (names from the order).
class LadrcController final : public SampledController<LadrcController>,
                              public TunableController<LadrcControllerParams> {
 public:
  explicit LadrcController(const LadrcControllerParams& params);
  [[nodiscard]] std::span<const DiagnosticInfo> diagnostics() const noexcept override;
  [[nodiscard]] double b0() const noexcept { return b0_; }
  [[nodiscard]] const DiscreteLinearEso& observer() const noexcept { return eso_; }

 private:
  EHS_RT_SAMPLED_LAW_HOOKS(LadrcController);
  EHS_RT_RUNTIME_PARAMS_HOOKS(LadrcControllerParams);

  /// The pending slot of a run-time change: the parameters, b0 and the ESO designed at Ts.
  struct Prepared {
    LadrcControllerParams p;
    double b0 = 0.0;
    DiscreteLinearEso eso;
  };
  Prepared prepared_;
  int order_;  ///< fixed for the controller's life (the state's dimension)
  LadrcControllerParams p_;
  double b0_ = 0.0;
  DiscreteLinearEso eso_;
};

}  // namespace ehs::rt

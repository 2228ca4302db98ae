// SPDX-License-Identifier: BSD-3-Clause
// The simulated ("true") plant: the EHS model (1)-(6) with the friction of (33), a load force
// profile and per-parameter uncertainty. The controller and observer never see this; they use
// the nominal model::Coefficients.
//
//   dx1/dt = x2
//   m dx2/dt = -k x1 - b x2 + A_p x3 - F_L(t) - F_F(x2)                                (5)
//   dx3/dt = -h2 x2 - h3 x3 + b_u sqrt(P_s - sgn(u) x3) u                              (4),(6)
//   F_F(v) = f_v v + tanh(s v) [f_c + (f_s - f_c) exp(-(v/c_s)^2)]                     (33)
//
// (33) is printed with exp(-(v/c_s)), which grows without bound for v < 0; the Stribeck term is
// exp(-(v/c_s)^2). The printed tanh(v) has slope s = 1 s/m; s is a setting (docs/paper-deviations.md item 3).
#pragma once

#include <array>
#include <cmath>
#include <numbers>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

#include "ehs/model/normal_form.hpp"
#include "ehs/model/plant_params.hpp"

namespace ehs::sim {

/// Friction (33), corrected. Defaults are the paper's values.
struct FrictionParams {
  double fv_Ns_per_m = 121.5;
  double fc_N = 51.3;
  double fs_N = 621.4;
  double cs_m_per_s = 0.07;
  double tanh_slope_s_per_m = 1.0;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.fv_Ns_per_m, {"fv", "N s/m", "viscous friction coefficient f_v of (33)"}, non_negative());
    v.number(self.fc_N, {"fc", "N", "Coulomb friction f_c of (33)"}, non_negative());
    v.number(self.fs_N, {"fs", "N", "static friction f_s of (33)"}, non_negative());
    v.number(self.cs_m_per_s, {"cs", "m/s", "Stribeck velocity c_s of (33) (exponent squared: docs/paper-deviations.md item 3)"},
             positive());
    v.number(self.tanh_slope_s_per_m, {"tanh_slope", "s/m", "slope of tanh(slope * v) in (33); the paper prints 1"},
             non_negative());
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

/// F_F(v) of (33) and dF_F/dv. F_F is defined inline below (it runs at every integrator stage),
/// with std::tanh; friction_force_N<true> evaluates the tanh through std::exp (detail::tanh_via_exp).
template <bool TanhViaExp = false>
[[nodiscard]] double friction_force_N(const FrictionParams& f, double v) noexcept;
[[nodiscard]] double friction_slope_Ns_per_m(const FrictionParams& f, double v) noexcept;

enum class LoadKind { Constant, Step, Sine };

/// External load force F_L(t). Constant: value_N from t = 0. Step: 0 before step_time_s,
/// value_N after. Sine: value_N + amplitude_N sin(2 pi frequency_Hz t).
struct LoadParams {
  LoadKind kind = LoadKind::Constant;
  double value_N = 1000.0;
  double step_time_s = 0.0;
  double amplitude_N = 0.0;
  double frequency_Hz = 0.0;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.choice(self.kind, {"type", "-", "load force profile F_L(t)"},
             Choices<LoadKind>{{{"constant", LoadKind::Constant}, {"step", LoadKind::Step}, {"sine", LoadKind::Sine}}});
    v.number(self.value_N, {"value_N", "N", "constant value, step height, or sine mean of F_L"}, finite());
    v.number(self.step_time_s, {"step_time_s", "s", "time of the load step (load.type = \"step\")"}, non_negative());
    v.number(self.amplitude_N, {"amplitude_N", "N", "sine amplitude (load.type = \"sine\")"}, finite());
    v.number(self.frequency_Hz, {"frequency_Hz", "Hz", "sine frequency (load.type = \"sine\")"}, non_negative());
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

[[nodiscard]] double load_force_N(const LoadParams& l, double t) noexcept;  ///< inline below
/// dF_L/dt (the step's impulse is left out).
[[nodiscard]] double load_force_rate_N_per_s(const LoadParams& l, double t) noexcept;

/// Relative deviation of each physical parameter of the *simulated* plant: true = nominal (1 + d).
/// Each deviation must be > -1.
struct Uncertainty {
  model::PlantParams rel{0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0};

  /// One relative deviation per plant parameter, named like it (uncertainty.m, ...), > -1.
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    param::for_each_number(self.rel, [&v](const param::Info& i, auto& x) {
      const std::string doc = "relative deviation of the simulated plant's " + std::string(i.name) +
                              " (" + std::string(i.doc) + "): true = nominal * (1 + value)";
      v.number(x, {i.name, "-", doc}, param::greater_than(-1.0));
    });
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
  [[nodiscard]] model::PlantParams apply(const model::PlantParams& nominal) const noexcept;
};

/// The fixed uncertainty pattern of the paper scenarios (docs/paper-deviations.md item 5): m +20 %, k -20 %,
/// b -20 %, beta_e -20 %, V_t +20 %, C_d -20 %, w -20 %, everything else nominal.
/// scenarios/paper/*.toml spell it out as uncertainty.*; a test checks they agree.
[[nodiscard]] Uncertainty paper_uncertainty_pattern() noexcept;

using PlantState = std::array<double, 3>;  ///< x1 [m], x2 [m/s], x3 = P_L [Pa]

/// The true plant.
class TruePlant {
 public:
  TruePlant(const model::PlantParams& true_params, const FrictionParams& friction,
            const LoadParams& load);

  /// dx/dt of (5)-(6) for valve current u [mA]. sqrt of a negative valve drop is taken as 0
  /// (the simulator stops before that: |P_L| >= P_s).
  /// TanhViaExp: friction (33)'s tanh through std::exp (the sampled simulator and its check; the
  /// continuous simulator keeps std::tanh, whose error-controlled integration its recorded results use).
  template <bool TanhViaExp = false>
  [[nodiscard]] PlantState derivative(const PlantState& x, double u_mA, double t) const noexcept;

  /// The true normal-form states of (7)-(9) and the lumped disturbance z4 = d, computed as
  /// docs/paper-deviations.md item 9 explains: z3 = true acceleration, z4 = dz3/dt - alpha(z) - beta(z,u) u, with alpha
  /// and beta from the nominal coefficients `nominal`.
  [[nodiscard]] std::array<double, 4> normal_form(const PlantState& x, double u_mA, double t,
                                                  const model::Coefficients& nominal) const noexcept;

  [[nodiscard]] const model::Coefficients& coefficients() const noexcept { return c_; }

 private:
  model::Coefficients c_;
  FrictionParams f_;
  LoadParams l_;
};

// The right-hand side, inline: the sampled simulator evaluates it at every stage of its
// integrator (13 per Fehlberg 7(8) step), and a call through another translation unit was a
// measurable part of a Monte Carlo draw (docs/design-tools.md, Speed).

namespace detail {
// tanh(y) = (1 - e) / (1 + e) with e = exp(-2 |y|), sign of y. glibc's tanh (through expm1) was
// 40 % of a Monte Carlo draw's time, std::exp about 3 x cheaper. The absolute error is at most a
// few 1e-16 (the cancellation in 1 - e for small |y|): below 1e-13 N of friction force, rounding.
// The sampled simulator's metrics move by <= 2e-12 relative with it; the continuous simulator's
// error-controlled steps amplify such rounding to 1e-4 relative (docs/design-tools.md, Speed), so
// it keeps std::tanh.
inline double tanh_via_exp(double y) noexcept {
  const double e = std::exp(-2.0 * std::abs(y));
  return std::copysign((1.0 - e) / (1.0 + e), y);
}
}  // namespace detail

template <bool TanhViaExp>
inline double friction_force_N(const FrictionParams& f, double v) noexcept {
  const double q = v / f.cs_m_per_s;
  const double y = f.tanh_slope_s_per_m * v;
  const double th = TanhViaExp ? detail::tanh_via_exp(y) : std::tanh(y);
  return f.fv_Ns_per_m * v + th * (f.fc_N + (f.fs_N - f.fc_N) * std::exp(-q * q));  // (33)
}

inline double load_force_N(const LoadParams& l, double t) noexcept {
  switch (l.kind) {
    case LoadKind::Constant: return l.value_N;
    case LoadKind::Step: return t >= l.step_time_s ? l.value_N : 0.0;
    case LoadKind::Sine: return l.value_N + l.amplitude_N * std::sin(2.0 * std::numbers::pi * l.frequency_Hz * t);
  }
  return 0.0;
}

template <bool TanhViaExp>
inline PlantState TruePlant::derivative(const PlantState& x, double u, double t) const noexcept {
  const double drop = model::valve_drop_Pa(c_, model::sgn(u), x[2]);
  const double acc = -c_.a1 * x[0] - c_.a2 * x[1] + c_.a3 * x[2] -
                     c_.inv_m * (load_force_N(l_, t) + friction_force_N<TanhViaExp>(f_, x[1]));  // (5)
  const double dp = -c_.h2 * x[1] - c_.h3 * x[2] + c_.bu * std::sqrt(drop > 0.0 ? drop : 0.0) * u;  // (6)
  return {x[1], acc, dp};
}

}  // namespace ehs::sim

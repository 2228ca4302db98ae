// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/ladrc.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>

#include "ehs/model/normal_form.hpp"
#include "ehs/rt/plausibility.hpp"

namespace ehs::rt {

std::string LadrcParams::validate(std::string_view prefix) const {
  return param::check(*this, prefix);
}

double ladrc_default_b0(const model::Coefficients& c, int order) noexcept {
  const double Kq = c.bu * std::sqrt(c.Ps) / c.h2;
  const double wh = std::sqrt(c.a3 * c.h2);
  return Kq * std::pow(wh, order - 1);
}

namespace {
double factorial(int k) {
  double f = 1.0;
  for (int i = 2; i <= k; ++i) f *= i;
  return f;
}
}  // namespace

DiscreteLinearEso::DiscreteLinearEso(int order, double Ts, double b0, double wo) : n_(order), Ts_(Ts), b0_(b0) {
  if (order < 1 || order > 3) throw std::invalid_argument("ladrc.order: must be 1, 2 or 3");
  if (!(std::isfinite(Ts) && Ts > 0.0)) throw std::invalid_argument("axis.sample_time_s: must be finite and > 0");
  if (!(std::isfinite(b0) && b0 > 0.0)) throw std::invalid_argument("ladrc.b0: must be finite and > 0");
  if (!(std::isfinite(wo) && wo > 0.0))
    throw std::invalid_argument("ladrc.observer_bandwidth_rad_s: must be finite and > 0");
  const int N = order + 1;
  // Time-scaled coordinates x~_i = x_i Ts^(i-1): Phi~_ij = 1/(j-i)!, independent of Ts, so the
  // Ackermann computation is well conditioned; Lc_i = Lc~_i / Ts^(i-1).
  Eigen::MatrixXd P = Eigen::MatrixXd::Zero(N, N);
  for (int i = 0; i < N; ++i)
    for (int j = i; j < N; ++j) P(i, j) = 1.0 / factorial(j - i);
  Eigen::RowVectorXd H = P.row(0);  // C Phi
  Eigen::MatrixXd O(N, N);
  Eigen::RowVectorXd row = H;
  for (int i = 0; i < N; ++i) {
    O.row(i) = row;
    row = row * P;
  }
  const double beta = std::exp(-wo * Ts);
  Eigen::MatrixXd pP = Eigen::MatrixXd::Identity(N, N);  // (P - beta I)^N
  for (int i = 0; i < N; ++i) pP = pP * (P - beta * Eigen::MatrixXd::Identity(N, N));
  Eigen::VectorXd eN = Eigen::VectorXd::Zero(N);
  eN(N - 1) = 1.0;
  const Eigen::VectorXd Ls = pP * O.fullPivLu().solve(eN);
  for (int i = 0; i < N; ++i) {
    Lc_[static_cast<std::size_t>(i)] = Ls(i) / std::pow(Ts, i);
    for (int j = i; j < N; ++j) Phi_[static_cast<std::size_t>(4 * i + j)] = std::pow(Ts, j - i) / factorial(j - i);
  }
  for (int i = 0; i < order; ++i) Gamma_[static_cast<std::size_t>(i)] = b0 * std::pow(Ts, order - i) / factorial(order - i);
}

void DiscreteLinearEso::initialise(double y0) noexcept { x_ = {y0, 0.0, 0.0, 0.0}; }

void DiscreteLinearEso::predict(double u) noexcept {
  const int N = n_ + 1;
  std::array<double, 4> x{};
  for (int i = 0; i < N; ++i) {
    double s = Gamma_[static_cast<std::size_t>(i)] * u;
    for (int j = i; j < N; ++j) s += Phi_[static_cast<std::size_t>(4 * i + j)] * x_[static_cast<std::size_t>(j)];
    x[static_cast<std::size_t>(i)] = s;
  }
  x_ = x;
}

void DiscreteLinearEso::predict_over(double u, double dt) noexcept {
  if (dt >= 0.5 * Ts_ && dt <= 1.5 * Ts_) {
    predict(u);
    return;
  }
  const int N = n_ + 1;
  double pw[5] = {1.0, 0.0, 0.0, 0.0, 0.0};  // dt^k / k!
  for (int k = 1; k < 5; ++k) pw[k] = pw[k - 1] * dt / k;
  std::array<double, 4> x{};
  for (int i = 0; i < N; ++i) {
    double s = i < n_ ? b0_ * pw[n_ - i] * u : 0.0;
    for (int j = i; j < N; ++j) s += pw[j - i] * x_[static_cast<std::size_t>(j)];
    x[static_cast<std::size_t>(i)] = s;
  }
  x_ = x;
}

void DiscreteLinearEso::correct(double y) noexcept {
  const double innov = y - x_[0];
  for (int i = 0; i <= n_; ++i) x_[static_cast<std::size_t>(i)] += Lc_[static_cast<std::size_t>(i)] * innov;
}

double ladrc_law(int n, double wc, double b0, const std::array<double, 4>& x, const ReferenceSample& ref,
                 bool ff) noexcept {
  const double r[4] = {ref.r, ff ? ref.rd : 0.0, ff ? ref.rdd : 0.0, ff ? ref.rddd : 0.0};
  // K_i = C(n, i) wc^(n-i)
  static constexpr double binom[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 2, 0}, {1, 3, 3}};
  double u0 = r[n] - x[static_cast<std::size_t>(n)];
  double w = wc;  // wc^(n-i), built from i = n-1 down to 0
  for (int i = n - 1; i >= 0; --i, w *= wc) u0 += binom[n][i] * w * (r[i] - x[static_cast<std::size_t>(i)]);
  return u0 / b0;
}

std::string LadrcControllerParams::validate() const {
  if (auto m = axis.validate("axis."); !m.empty()) return m;
  if (auto m = plant.validate("plant."); !m.empty()) return m;
  if (auto m = check_joint_rules(plant, axis.rated_current_mA); !m.empty()) return m;
  if (auto m = ladrc.validate("ladrc."); !m.empty()) return m;
  if (auto m = reference.validate("reference."); !m.empty()) return m;
  return {};
}

namespace {
double chosen_b0(const LadrcControllerParams& p) {
  return p.ladrc.b0 > 0.0 ? p.ladrc.b0 : ladrc_default_b0(model::derive_coefficients(p.plant), p.ladrc.order);
}

constexpr DiagnosticInfo kOrder1[] = {
    {"x1_hat", "m", "ESO estimate of the position y"},
    {"f_hat", "m/s", "ESO estimate of the total disturbance f of y' = f + b0 u"},
};
constexpr DiagnosticInfo kOrder2[] = {
    {"x1_hat", "m", "ESO estimate of the position y"},
    {"x2_hat", "m/s", "ESO estimate of the velocity y'"},
    {"f_hat", "m/s^2", "ESO estimate of the total disturbance f of y'' = f + b0 u"},
};
constexpr DiagnosticInfo kOrder3[] = {
    {"x1_hat", "m", "ESO estimate of the position y"},
    {"x2_hat", "m/s", "ESO estimate of the velocity y'"},
    {"x3_hat", "m/s^2", "ESO estimate of the acceleration y''"},
    {"f_hat", "m/s^3", "ESO estimate of the total disturbance f of y''' = f + b0 u"},
};
}  // namespace

LadrcController::LadrcController(const LadrcControllerParams& params)
    : SampledController(checked(params).axis, false, params.reference),
      order_(params.ladrc.order),
      p_(params),
      b0_(chosen_b0(p_)),
      eso_(p_.ladrc.order, p_.axis.sample_time_s, b0_, p_.ladrc.observer_bandwidth_rad_s) {}

std::string LadrcController::law_prepare(const LadrcControllerParams& p) {
  if (p.ladrc.order != order_) {
    return "ladrc.order: cannot change at run time (running at order " + std::to_string(order_) + ", got " +
           std::to_string(p.ladrc.order) + "; create a new controller)";
  }
  prepared_.p = p;
  prepared_.b0 = chosen_b0(p);
  prepared_.eso = DiscreteLinearEso(p.ladrc.order, p.axis.sample_time_s, prepared_.b0, p.ladrc.observer_bandwidth_rad_s);
  return {};
}

void LadrcController::law_adopt() noexcept {
  p_ = prepared_.p;
  b0_ = prepared_.b0;
  eso_.adopt_design(prepared_.eso);  // the estimate is kept
}

std::span<const DiagnosticInfo> LadrcController::diagnostics() const noexcept {
  switch (p_.ladrc.order) {
    case 1: return kOrder1;
    case 2: return kOrder2;
    default: return kOrder3;
  }
}

void LadrcController::law_reset() noexcept { eso_.initialise(0.0); }

void LadrcController::initialise(const AxisInput& in) noexcept { eso_.initialise(in.position_m); }

void LadrcController::observe(const AxisInput& in, double u_applied_mA, double interval_s) noexcept {
  eso_.predict_over(u_applied_mA, interval_s);  // the actual interval (late/early samples)
  eso_.correct(in.position_m);
}

void LadrcController::predict_only(double u_applied_mA) noexcept { eso_.predict(u_applied_mA); }

LawCommand LadrcController::command(const AxisInput&, const Setpoint& sp, double) noexcept {
  return {ladrc_law(p_.ladrc.order, p_.ladrc.controller_bandwidth_rad_s, b0_, eso_.state(), sp.now(),
                    p_.ladrc.reference_feedforward),
          false, 0.0};
}

void LadrcController::write_diagnostics(double* d) const noexcept {
  const auto& x = eso_.state();
  for (std::size_t i = 0; i < 4; ++i) d[i] = x[i];
}

}  // namespace ehs::rt

// SPDX-License-Identifier: BSD-3-Clause
// The linearised sampled closed loop of `ehs check` (docs/design-tools.md): the one-sample map
// of plant (integrated over the period, ZOH, delay), spool, discrete HGESO and law (55) with its
// k_d bound and lead, along the scenario's trajectory, and its Jacobian and spectral radius.
// The verdict and the rules at Ts are in sampled_check.cpp.
#include <Eigen/Dense>
#include <algorithm>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "ehs/analysis/sampled_check.hpp"
#include "ehs/model/normal_form.hpp"
#include "ehs/rt/backstepping.hpp"
#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/sim/sensors.hpp"
#include "ehs/sim/true_plant.hpp"
#include "ehs/sim/two_chamber.hpp"
#include "sampled_reference.hpp"

namespace ehs::analysis {
namespace {

namespace odeint = boost::numeric::odeint;
using Q = std::array<double, 5>;  // x1, x2, x3, spool i, spool di/dt
using QC = std::array<double, 6>;  // the two-chamber plant: x, v, p_A, p_B, spool i, spool di/dt

/// Fixed-step RK4 substeps per sample: deterministic and smooth in the initial state, so central
/// differences are clean (an error-controlled integrator's step choices are not).
int substeps_for(double dt) { return std::max(4, static_cast<int>(std::ceil(dt / 25e-6))); }

/// Integrates plant + spool over [t0, t1) under the held coil current u: the state is the plant's
/// N - 2 states ((6)'s x1, x2, x3 or the two-chamber plant's x, v, p_A, p_B) and the spool's two.
template <class Plant, std::size_t N>
void integrate_plant(const Plant& plant, const sim::SpoolParams& spool, std::array<double, N>& q, double u, double t0,
                     double t1) {
  constexpr std::size_t P = N - 2;
  if (!(t1 > t0)) return;
  const double omega = 2.0 * std::numbers::pi * spool.bandwidth_Hz;
  auto rhs = [&](const std::array<double, N>& s, std::array<double, N>& ds, double t) {
    const double i = spool.order == 0 ? u : s[P];
    std::array<double, P> x;
    for (std::size_t j = 0; j < P; ++j) x[j] = s[j];
    const auto dx = plant.template derivative<true>(x, i, t);  // as the simulator
    for (std::size_t j = 0; j < P; ++j) ds[j] = dx[j];
    double sp[2] = {s[P], s[P + 1]};
    double dsp[2] = {0.0, 0.0};
    sim::spool_derivative(spool, omega, sp, u, dsp);
    ds[P] = dsp[0];
    ds[P + 1] = dsp[1];
  };
  odeint::runge_kutta4<std::array<double, N>> rk;
  const int n = substeps_for(t1 - t0);
  const double h = (t1 - t0) / n;
  for (int j = 0; j < n; ++j) rk.do_step(rhs, q, t0 + j * h, h);
}

struct DelaySplit {
  std::size_t m;   // whole samples
  double f;        // fraction of a sample
  std::size_t H;   // history length
};
DelaySplit split_delay(double delay_s, double Ts) {
  const double d = std::max(0.0, delay_s / Ts);
  double m = std::floor(d + 1e-12);
  double f = d - m;
  if (f < 1e-9) f = 0.0;
  const auto mi = static_cast<std::size_t>(m);
  return {mi, f, mi + 1 + (f > 0.0 ? 1 : 0)};
}

double spectral_radius_of(const Eigen::MatrixXd& J) {
  if (!J.allFinite()) return std::numeric_limits<double>::infinity();
  Eigen::EigenSolver<Eigen::MatrixXd> es(J, false);
  if (es.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  return es.eigenvalues().cwiseAbs().maxCoeff();
}

/// The two-chamber plant's pressure-level mode: the chambers' common pressure, the direction
/// (dp_A, dp_B) = (alpha, 1) that leaves the piston force A_A (p_A - alpha p_B) unchanged. Set by
/// the valve's null flow and the leakage, not by the controller (a critically lapped valve without
/// leakage holds it exactly: eigenvalue 1). The radius of the loop leaves out eigenvalues whose
/// eigenvector lies (cosine >= 0.9) along it (docs/fidelity.md, "ehs check on the two-chamber plant").
double loop_radius_of(const Eigen::MatrixXd& J, bool chambers, double alpha) {
  if (!chambers) return spectral_radius_of(J);
  if (!J.allFinite()) return std::numeric_limits<double>::infinity();
  Eigen::EigenSolver<Eigen::MatrixXd> es(J, true);
  if (es.info() != Eigen::Success) return std::numeric_limits<double>::infinity();
  const double norm = std::sqrt(alpha * alpha + 1.0);
  double rho = 0.0;
  for (Eigen::Index i = 0; i < J.rows(); ++i) {
    const Eigen::VectorXcd v = es.eigenvectors().col(i);
    const double along = std::abs((alpha * v(2) + v(3)) / norm) / v.norm();
    if (along >= 0.9) continue;
    rho = std::max(rho, std::abs(es.eigenvalues()(i)));
  }
  return rho;
}

}  // namespace

// Layout: [x1 x2 x3 | spool (order entries) | z1 z2 z3 z4 | c_k c_k-1 ... c_k-H+1]; the
// two-chamber plant's [x v p_A p_B | ...].
struct SampledLoopLinearisation::Layout {
  std::size_t plant, spool, obs, hist, n;
  Layout(const sim::SampledLoopSpec& spec, std::size_t H)
      : plant(spec.true_plant.model == sim::PlantModel::TwoChamber ? 4 : 3),
        spool(static_cast<std::size_t>(spec.spool.order)),
        obs(plant + spool),
        hist(obs + 4),
        n(hist + H) {}
};

SampledLoopLinearisation::SampledLoopLinearisation(const rt::HgesoControllerParams& p, const sim::SampledLoopSpec& spec,
                                                   bool along_reference, bool simulate)
    : p_(p), spec_(spec), c_(model::derive_coefficients(p.model_plant())) {
  if (simulate || !along_reference) {
    rt::HgesoBacksteppingController controller(p_);
    run_ = sim::simulate_sampled(spec_, controller);
  } else if (auto e = spec_.validate(); !e.empty()) {
    throw std::invalid_argument(e);
  }
  prepare(along_reference);
}

SampledLoopLinearisation::SampledLoopLinearisation(const rt::HgesoControllerParams& p, const sim::SampledLoopSpec& spec,
                                                   sim::RunResult run, bool along_reference)
    : p_(p), spec_(spec), run_(std::move(run)), c_(model::derive_coefficients(p.model_plant())) {
  prepare(along_reference);
}


void SampledLoopLinearisation::prepare(bool along_reference) {
  const double Ts0 = p_.axis.sample_time_s;
  if (along_reference) {
    const sim::TruePlant plant(spec_.true_params, spec_.friction, spec_.load);
    const rt::Reference ref(p_.reference);
    const auto n = static_cast<std::size_t>(std::floor(spec_.duration_s / Ts0 + 1e-9));
    pts_.clear();
    for (std::size_t k = 0; k <= n; ++k) {
      const double t = static_cast<double>(k) * Ts0;
      pts_.push_back(detail::reference_row(plant, spec_.true_params, spec_.friction, spec_.load, ref, c_, t, t + 0.5 * Ts0));
    }
    if (spec_.true_plant.model == sim::PlantModel::TwoChamber) {
      // The chamber pressures of the reference's load pressure, split as a steady motion's.
      const sim::TwoChamberPlant chambers(spec_.true_params, spec_.friction, spec_.load, spec_.true_plant);
      for (auto& r : pts_) {
        const sim::ChamberState c = chambers.at_rest(r.x1, r.x2, r.x3);
        r.p_A = c[2];
        r.p_B = c[3];
      }
    }
  } else {
    pts_ = run_.trace;
  }
  const rt::HgesoBacksteppingController controller(p_);
  // The observer the controller built: the same Phi, Gamma and gains.
  obs_ = controller.observer().model();
  Lc_ = controller.observer().gains();
  lead_ = p_.law_lead_samples > 0.0
              ? rt::discretise_observer(c_, p_.law_lead_samples * p_.axis.sample_time_s)
              : rt::DiscreteObserverModel{{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 0, 0, 0}};
  const auto& tr = pts_;
  // c_k, the command the controller computed at sample k (what its observer predicts with):
  // the applied current of row k, or of row k + D under a delay of D samples (the computation
  // delay and sim.delay_samples).
  commands_.resize(tr.size(), 0.0);
  const std::size_t D = delay_samples();
  for (std::size_t k = 0; k < tr.size(); ++k) commands_[k] = k + D < tr.size() ? tr[k + D].u : tr.back().u;
  // The spool is linear and driven by the applied current only: re-integrate its state.
  spool_i_.assign(2 * tr.size(), 0.0);
  if (spec_.spool.order > 0 && along_reference) {
    for (std::size_t k = 0; k < tr.size(); ++k) spool_i_[2 * k] = tr[k].u;  // at rest at the held command
  } else if (spec_.spool.order > 0) {
    // The spool's equation does not depend on the plant: (6)'s plant drives the re-integration.
    const sim::TruePlant dummy(spec_.true_params, spec_.friction, spec_.load);
    Q q{};
    const double Ts = p_.axis.sample_time_s;
    for (std::size_t k = 0; k + 1 < tr.size(); ++k) {
      q[0] = tr[k].x1;
      q[1] = tr[k].x2;
      q[2] = tr[k].x3;
      integrate_plant(dummy, spec_.spool, q, tr[k].u, tr[k].t, tr[k].t + Ts);
      spool_i_[2 * (k + 1)] = q[3];
      spool_i_[2 * (k + 1) + 1] = q[4];
    }
  }
}

std::size_t SampledLoopLinearisation::delay_samples() const noexcept {
  return (spec_.computation_delay ? 1u : 0u) + static_cast<std::size_t>(spec_.delay_samples);
}

double SampledLoopLinearisation::base_delay_s() const noexcept {
  return static_cast<double>(delay_samples()) * p_.axis.sample_time_s;
}

std::size_t SampledLoopLinearisation::usable_samples() const noexcept {
  return pts_.size() > 1 ? pts_.size() - 1 : 0;
}

std::vector<double> SampledLoopLinearisation::scales(double delay_s) const {
  const DelaySplit d = split_delay(delay_s, p_.axis.sample_time_s);
  const Layout L(spec_, d.H);
  std::vector<double> s(L.n, 10.0);
  s[0] = 0.02;
  s[1] = 0.1;
  for (std::size_t j = 2; j < L.plant; ++j) s[j] = 1e6;
  if (L.spool >= 1) s[L.plant] = 10.0;
  if (L.spool >= 2) s[L.plant + 1] = 1e4;
  s[L.obs + 0] = 0.02;
  s[L.obs + 1] = 0.1;
  s[L.obs + 2] = 10.0;
  s[L.obs + 3] = 1e4;
  return s;
}

std::vector<double> SampledLoopLinearisation::state_at(std::size_t k) const { return state_at(k, base_delay_s()); }

std::vector<double> SampledLoopLinearisation::state_at(std::size_t k, double delay_s) const {
  const DelaySplit d = split_delay(delay_s, p_.axis.sample_time_s);
  const Layout L(spec_, d.H);
  const auto& r = pts_.at(k);
  std::vector<double> s(L.n, 0.0);
  s[0] = r.x1;
  s[1] = r.x2;
  if (L.plant == 4) {
    s[2] = r.p_A;
    s[3] = r.p_B;
  } else {
    s[2] = r.x3;
  }
  for (std::size_t j = 0; j < L.spool; ++j) s[L.plant + j] = spool_i_[2 * k + j];
  s[L.obs + 0] = r.z1_hat;
  s[L.obs + 1] = r.z2_hat;
  s[L.obs + 2] = r.z3_hat;
  s[L.obs + 3] = r.z4_hat;
  for (std::size_t j = 0; j < d.H; ++j) s[L.hist + j] = k >= j ? commands_[k - j] : 0.0;
  return s;
}

std::vector<double> SampledLoopLinearisation::map(const std::vector<double>& s, double t_k, double gain_factor,
                                                  double delay_s) const {
  const double Ts = p_.axis.sample_time_s;
  const DelaySplit d = split_delay(delay_s, Ts);
  const Layout L(spec_, d.H);
  // The simulated plant, its valve gain b_u scaled through k_v (b_u is proportional to k_v only).
  model::PlantParams tp = spec_.true_params;
  tp.kv_m_per_mA *= gain_factor;
  // The plant's state after the period, at L.plant + spool entries of `q6`.
  std::array<double, 6> q6{};
  if (L.plant == 4) {
    // The two-chamber plant: its valve gain scaled through k_v, or the rated flow (datasheet sizing).
    sim::TruePlantSettings ts = spec_.true_plant;
    ts.valve.rated_flow_m3_per_s *= gain_factor;
    const sim::TwoChamberPlant plant(tp, spec_.friction, spec_.load, ts);
    QC q{s[0], s[1], s[2], s[3], 0.0, 0.0};
    for (std::size_t j = 0; j < L.spool; ++j) q[4 + j] = s[4 + j];
    if (d.f > 0.0) integrate_plant(plant, spec_.spool, q, s[L.hist + d.m + 1], t_k, t_k + d.f * Ts);
    integrate_plant(plant, spec_.spool, q, s[L.hist + d.m], t_k + d.f * Ts, t_k + Ts);
    q6 = q;
  } else {
    const sim::TruePlant plant(tp, spec_.friction, spec_.load);
    Q q{s[0], s[1], s[2], 0.0, 0.0};
    for (std::size_t j = 0; j < L.spool; ++j) q[3 + j] = s[3 + j];
    // Command applied on [t_k, t_k + f Ts): c_{k-m-1}; on [t_k + f Ts, t_k+1): c_{k-m}.
    if (d.f > 0.0) integrate_plant(plant, spec_.spool, q, s[L.hist + d.m + 1], t_k, t_k + d.f * Ts);
    integrate_plant(plant, spec_.spool, q, s[L.hist + d.m], t_k + d.f * Ts, t_k + Ts);
    for (std::size_t j = 0; j < 5; ++j) q6[j] = q[j];
  }

  // The controller, as rt::HgesoBacksteppingController::step computes it (ideal ADC, no saturation).
  const model::Coefficients& c = c_;
  const rt::DiscreteObserverModel& M = obs_;
  const rt::DiscreteObserverModel& lead = lead_;
  const auto& Lc = Lc_;
  const double c_prev = s[L.hist];
  std::array<double, 4> z{s[L.obs], s[L.obs + 1], s[L.obs + 2], s[L.obs + 3]};
  const double y = q6[0];
  {
    const double bu = model::beta(c, z[0], z[1], z[2], model::sgn(c_prev)) * c_prev;
    std::array<double, 4> n{};
    for (std::size_t i = 0; i < 4; ++i) {
      const double* row = &M.Phi[4 * i];
      n[i] = row[0] * z[0] + row[1] * z[1] + row[2] * z[2] + row[3] * z[3] + M.Gamma[i] * bu;
    }
    const double innovation = y - n[0];
    for (std::size_t i = 0; i < 4; ++i) z[i] = n[i] + Lc[i] * innovation;
  }
  std::array<double, 4> zl{};
  {
    const double bu = model::beta(c, z[0], z[1], z[2], model::sgn(c_prev)) * c_prev;
    for (std::size_t i = 0; i < 4; ++i) {
      const double* row = &lead.Phi[4 * i];
      zl[i] = row[0] * z[0] + row[1] * z[1] + row[2] * z[2] + row[3] * z[3] + lead.Gamma[i] * bu;
    }
  }
  rt::BacksteppingGains g = p_.gains;
  g.kd_max_rad_s = p_.kd_bound_rad_s();
  const rt::Reference ref(p_.reference);
  const rt::BacksteppingTerms t = rt::backstepping_law(c, g, zl, ref.at(t_k + Ts + p_.law_lead_samples * Ts));

  std::vector<double> out(L.n, 0.0);
  for (std::size_t j = 0; j < L.plant + L.spool; ++j) out[j] = q6[j];
  for (std::size_t i = 0; i < 4; ++i) out[L.obs + i] = z[i];
  out[L.hist] = t.u_mA;
  for (std::size_t j = 1; j < d.H; ++j) out[L.hist + j] = s[L.hist + j - 1];
  return out;
}

std::vector<double> SampledLoopLinearisation::map_from_trajectory(std::size_t k) const {
  return map(state_at(k), pts_.at(k).t, 1.0, base_delay_s());
}

std::vector<double> SampledLoopLinearisation::jacobian(std::size_t k, double gain_factor, double delay_s,
                                                      double relative_step) const {
  const std::vector<double> s0 = state_at(k, delay_s);
  const std::vector<double> sc = scales(delay_s);
  const std::size_t n = s0.size();
  const double t_k = pts_.at(k).t;
  std::vector<double> J(n * n);
  std::vector<double> sp = s0, sm = s0;
  for (std::size_t j = 0; j < n; ++j) {
    const double h = relative_step * sc[j];
    sp[j] = s0[j] + h;
    sm[j] = s0[j] - h;
    const std::vector<double> fp = map(sp, t_k, gain_factor, delay_s);
    const std::vector<double> fm = map(sm, t_k, gain_factor, delay_s);
    sp[j] = s0[j];
    sm[j] = s0[j];
    // Scaled coordinates (every state of order one): J_s = S^-1 J S, same eigenvalues.
    for (std::size_t i = 0; i < n; ++i) J[j * n + i] = (fp[i] - fm[i]) / (2.0 * h) * sc[j] / sc[i];
  }
  return J;
}

double SampledLoopLinearisation::spectral_radius(std::size_t k, double gain_factor, double delay_s,
                                                 double relative_step) const {
  const std::vector<double> J = jacobian(k, gain_factor, delay_s, relative_step);
  const auto n = static_cast<Eigen::Index>(std::llround(std::sqrt(static_cast<double>(J.size()))));
  return loop_radius_of(Eigen::Map<const Eigen::MatrixXd>(J.data(), n, n),
                        spec_.true_plant.model == sim::PlantModel::TwoChamber, spec_.true_params.area_ratio);
}

double SampledLoopLinearisation::window_radius(std::size_t k, std::size_t window, double gain_factor, double delay_s,
                                               double relative_step) const {
  const std::size_t W = std::max<std::size_t>(1, std::min(window, usable_samples() - std::min(k, usable_samples())));
  Eigen::MatrixXd P;
  for (std::size_t i = 0; i < W; ++i) {
    const std::vector<double> J = jacobian(k + i, gain_factor, delay_s, relative_step);
    const auto n = static_cast<Eigen::Index>(std::llround(std::sqrt(static_cast<double>(J.size()))));
    const Eigen::Map<const Eigen::MatrixXd> Jm(J.data(), n, n);
    P = i == 0 ? Eigen::MatrixXd(Jm) : Eigen::MatrixXd(Jm * P);
  }
  const double rho =
      loop_radius_of(P, spec_.true_plant.model == sim::PlantModel::TwoChamber, spec_.true_params.area_ratio);
  return std::pow(rho, 1.0 / static_cast<double>(W));
}

}  // namespace ehs::analysis

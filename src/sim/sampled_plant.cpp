// SPDX-License-Identifier: BSD-3-Clause
// The sampled loop's plant (SampledPlant, sim/sampled_loop.hpp): the true plant (the paper's or the
// two-chamber plant) integrated between sample instants under a held valve current.
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "ehs/model/normal_form.hpp"
#include "ehs/sim/sampled_loop.hpp"

namespace ehs::sim {

namespace {

using State = std::array<double, 5>;
// Multiplying by the inverse scale is cheaper than dividing in the right-hand side.
constexpr State kInvScale{1.0 / kSampledScale[0], 1.0 / kSampledScale[1], 1.0 / kSampledScale[2],
                          1.0 / kSampledScale[3], 1.0 / kSampledScale[4]};
namespace odeint = boost::numeric::odeint;

std::string describe(double t, const PlantState& x, const std::array<double, 2>& s) {
  char buf[256];
  std::snprintf(buf, sizeof buf, "t = %.6g s, state x1 = %.6g m, x2 = %.6g m/s, x3 = %.6g Pa, spool i = %.6g mA", t,
                x[0], x[1], x[2], s[0]);
  return buf;
}

}  // namespace

SampledPlant::SampledPlant(const SampledLoopSpec& spec)
    : plant_(spec.true_params, spec.friction, spec.load),
      spool_(spec.spool),
      omega_(2.0 * std::numbers::pi * spec.spool.bandwidth_Hz),
      stroke_m_(spec.stroke_m),
      Ps_(spec.true_params.Ps_Pa),
      tol_(spec.integration),
      dt_(spec.integration.initial_step_s),
      budget_(spec.integration.max_steps_per_s, spec.integration.max_wall_time_s, spec.duration_s) {
  if (auto e = spec.validate(); !e.empty()) throw std::invalid_argument(e);
  if (spec.true_plant.model == PlantModel::TwoChamber) {
    chambers_.emplace(spec.true_params, spec.friction, spec.load, spec.true_plant);
    // Beyond a stop by more than 20 times the static penetration under P_s A_A (at least 1 mm):
    // the contact cannot hold the piston, the run stops.
    stop_margin_m_ = std::max(1e-3, 20.0 * chambers_->static_penetration_m());
    const ChamberState c = chambers_->at_rest(spec.x0[0], spec.x0[1], spec.x0[2]);
    for (int i = 0; i < 4; ++i) q_[i] = c[i] / kChamberScale[i];
  } else {
    for (int i = 0; i < 3; ++i) q_[i] = spec.x0[i] / kSampledScale[i];
  }
}

PlantState SampledPlant::state() const noexcept {
  if (chambers_) {
    const ChamberState c = chamber_state();
    return {c[0], c[1], chambers_->load_pressure_Pa(c)};
  }
  return {q_[0] * kSampledScale[0], q_[1] * kSampledScale[1], q_[2] * kSampledScale[2]};
}

ChamberState SampledPlant::chamber_state() const noexcept {
  return {q_[0] * kChamberScale[0], q_[1] * kChamberScale[1], q_[2] * kChamberScale[2], q_[3] * kChamberScale[3]};
}

std::array<double, 2> SampledPlant::spool_state() const noexcept {
  const std::size_t at = chambers_ ? 4 : 3;
  return {q_[at] * kSampledScale[3], q_[at + 1] * kSampledScale[4]};
}

double SampledPlant::valve_current_mA(double u_mA) const noexcept {
  return spool_.order == 0 ? u_mA : spool_state()[0];
}

double SampledPlant::stop_force_N(double i_mA) const noexcept {
  if (!chambers_) return 0.0;
  ChamberFlows f;
  (void)chambers_->derivative(chamber_state(), i_mA, t_, &f);
  return f.F_stop;
}

std::array<double, 4> SampledPlant::normal_form(double i_mA, const model::Coefficients& nominal) const noexcept {
  if (chambers_) return chambers_->normal_form(chamber_state(), i_mA, t_, nominal);
  return plant_.normal_form(state(), i_mA, t_, nominal);
}

bool SampledPlant::advance(double u_mA, double t_end_s) {
  const bool rk78 = tol_.method == SampledIntegrator::Fehlberg78;
  if (chambers_) {
    switch (spool_.order) {
      case 1: return rk78 ? advance_chambers<5, true>(u_mA, t_end_s) : advance_chambers<5, false>(u_mA, t_end_s);
      case 2: return rk78 ? advance_chambers<6, true>(u_mA, t_end_s) : advance_chambers<6, false>(u_mA, t_end_s);
      default: return rk78 ? advance_chambers<4, true>(u_mA, t_end_s) : advance_chambers<4, false>(u_mA, t_end_s);
    }
  }
  switch (spool_.order) {
    case 1: return rk78 ? advance_n<4, true>(u_mA, t_end_s) : advance_n<4, false>(u_mA, t_end_s);
    case 2: return rk78 ? advance_n<5, true>(u_mA, t_end_s) : advance_n<5, false>(u_mA, t_end_s);
    default: return rk78 ? advance_n<3, true>(u_mA, t_end_s) : advance_n<3, false>(u_mA, t_end_s);
  }
}

namespace {
// The spool's part of a scaled right-hand side: state at q[P], q[P+1] (as many as its order).
template <std::size_t P, std::size_t N>
void spool_rhs(const SpoolParams& spool, double omega, const std::array<double, N>& q, std::array<double, N>& dq,
               double u_mA) {
  if constexpr (N > P) {
    double s[2] = {q[P] * kSampledScale[3], 0.0};
    if constexpr (N == P + 2) s[1] = q[P + 1] * kSampledScale[4];
    double ds[2];
    spool_derivative(spool, omega, s, u_mA, ds);
    dq[P] = ds[0] * kInvScale[3];
    if constexpr (N == P + 2) dq[P + 1] = ds[1] * kInvScale[4];
  }
}
}  // namespace

template <std::size_t N, bool Fehlberg78>
bool SampledPlant::advance_n(double u_mA, double t_end_s) {
  using StateN = std::array<double, N>;
  // Right-hand side on the scaled state: the plant (5)-(6) driven by the spool output i, and
  // the spool driven by the held coil current u_mA.
  auto rhs = [this, u_mA](const StateN& q, StateN& dq, double t) {
    ++stats_.rhs_evaluations;
    const PlantState x{q[0] * kSampledScale[0], q[1] * kSampledScale[1], q[2] * kSampledScale[2]};
    double i = u_mA;
    if constexpr (N >= 4) i = q[3] * kSampledScale[3];
    const PlantState dx = plant_.derivative<true>(x, i, t);
    dq[0] = dx[0] * kInvScale[0];
    dq[1] = dx[1] * kInvScale[1];
    dq[2] = dx[2] * kInvScale[2];
    spool_rhs<3>(spool_, omega_, q, dq, u_mA);
  };
  auto check = [this](const StateN& q) -> const char* {
    if (std::abs(q[0] * kSampledScale[0]) > stroke_m_) return "piston left the stroke (|x1| > stroke_m)";
    if (std::abs(q[2] * kSampledScale[2]) >= Ps_) return "|P_L| reached the supply pressure P_s";
    return nullptr;
  };
  return integrate<N, Fehlberg78>(rhs, kSampledScale, check, t_end_s);
}

template <std::size_t N, bool Fehlberg78>
bool SampledPlant::advance_chambers(double u_mA, double t_end_s) {
  using StateN = std::array<double, N>;
  const TwoChamberPlant& plant = *chambers_;
  auto rhs = [this, &plant, u_mA](const StateN& q, StateN& dq, double t) {
    ++stats_.rhs_evaluations;
    const ChamberState x{q[0] * kChamberScale[0], q[1] * kChamberScale[1], q[2] * kChamberScale[2],
                         q[3] * kChamberScale[3]};
    double i = u_mA;
    if constexpr (N >= 5) i = q[4] * kSampledScale[3];
    const ChamberState dx = plant.derivative<true>(x, i, t);
    for (std::size_t j = 0; j < 4; ++j) dq[j] = dx[j] / kChamberScale[j];
    spool_rhs<4>(spool_, omega_, q, dq, u_mA);
  };
  const double limit = plant.half_stroke_m() + stop_margin_m_;
  auto check = [limit](const StateN& q) -> const char* {
    if (std::abs(q[0] * kChamberScale[0]) > limit) return "piston went through an end stop (|x| > L/2 + stop margin)";
    return nullptr;
  };
  return integrate<N, Fehlberg78>(rhs, kChamberScale, check, t_end_s);
}

template <std::size_t N, bool Fehlberg78, class Rhs, class Scale, class Check>
bool SampledPlant::integrate(Rhs&& rhs, const Scale&, Check&& check, double t_end_s) {
  using StateN = std::array<double, N>;
  auto stepper = [this] {
    if constexpr (Fehlberg78) {
      return odeint::make_controlled(tol_.abs_tol, tol_.rel_tol, odeint::runge_kutta_fehlberg78<StateN>());
    } else {
      return odeint::make_controlled(tol_.abs_tol, tol_.rel_tol, odeint::runge_kutta_dopri5<StateN>());
    }
  }();
  StateN q;
  for (std::size_t j = 0; j < N; ++j) q[j] = q_[j];
  // Dormand-Prince reuses its last stage as the next first one (FSAL); the command changes at
  // the sample instant, so that derivative is recomputed here.
  StateN dq{};
  if constexpr (!Fehlberg78) rhs(q, dq, t_);
  auto try_step = [&](double& dt) {
    if constexpr (Fehlberg78) {
      return stepper.try_step(rhs, q, t_, dt);
    } else {
      return stepper.try_step(rhs, q, dq, t_, dt);
    }
  };
  const double t_min_step = 1e-12 * (1.0 + std::abs(t_end_s));
  const char* why = nullptr;
  while (t_end_s - t_ > t_min_step) {
    // Split what is left of the interval into equal steps no longer than the proposed one, so
    // that the last step is not a sliver that would shrink the next interval's first step.
    const double left = t_end_s - t_;
    const double n = std::ceil(left / dt_ * (1.0 - 1e-12));
    const bool last = n <= 1.0;
    double dt = last ? left : left / n;
    if (try_step(dt) == odeint::success) {
      ++stats_.steps;
      dt_ = dt;                // the proposal for the next step
      if (last) t_ = t_end_s;  // land exactly on the sample instant
      bool finite = true;
      for (double v : q) finite = finite && std::isfinite(v);
      why = finite ? check(q) : "state is not finite";
      if (why != nullptr) break;
    } else {
      ++stats_.rejected_steps;
      dt_ = dt;
      if (!(dt_ > t_min_step)) {
        why = "integration step size underflow";
        break;
      }
    }
    if (budget_.exhausted(stats_.steps + stats_.rejected_steps)) {
      budget_why_ = budget_.message();
      why = budget_why_.c_str();
      break;
    }
  }
  for (std::size_t j = 0; j < N; ++j) q_[j] = q[j];
  if (why != nullptr) {
    why_ = std::string("simulation stopped: ") + why + " at " + describe(t_, state(), spool_state());
    if (chambers_) {
      const ChamberState c = chamber_state();
      char buf[96];
      std::snprintf(buf, sizeof buf, ", p_A = %.6g Pa, p_B = %.6g Pa", c[2], c[3]);
      why_ += buf;
    }
    return false;
  }
  t_ = t_end_s;
  return true;
}

}  // namespace ehs::sim

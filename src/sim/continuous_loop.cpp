// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/sim/continuous_loop.hpp"

#include "ehs/sim/ode.hpp"
#include "ehs/sim/ode_cvode.hpp"
#include "ehs/sim/run_budget.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace ehs::sim {

std::string ContinuousSimParams::validate(std::string_view prefix) const {
  if (auto e = param::check(*this, prefix); !e.empty()) return e;
  if (output_interval_s > duration_s) {
    return param::join(prefix, "output_interval_s") + ": must be <= " + param::join(prefix, "duration_s") + " (got " +
           param::format_number(output_interval_s) + " > " + param::format_number(duration_s) + ")";
  }
  if (!std::isfinite(stroke_m) || stroke_m <= 0.0) {
    return param::join(prefix, "stroke_m") + ": must be finite and > 0 (got " + param::format_number(stroke_m) + ")";
  }
  // The trace is kept in memory: its size is bounded before the run (no overflowing row count).
  if (const double rows = output_rows(); !(rows <= static_cast<double>(max_trace_rows))) {
    const std::string d = param::join(prefix, "duration_s"), o = param::join(prefix, "output_interval_s"),
                      m = param::join(prefix, "max_trace_rows");
    char buf[200];
    std::snprintf(buf, sizeof buf, "%.6g / %.6g gives %.6g trace rows, more than %lld", duration_s, output_interval_s,
                  rows, static_cast<long long>(max_trace_rows));
    return o + ": " + d + " / " + o + " = " + buf + " = " + m + " (lengthen " + o + ", shorten " + d + " or raise " +
           m + ")";
  }
  return {};
}

double ContinuousSimParams::output_rows() const noexcept {
  return std::floor(duration_s / output_interval_s + 1e-9) + 1.0;
}

namespace {

using State = std::array<double, 7>;

// Per-component scales of the integrated state: a unit of scaled state is a typical magnitude.
constexpr State kScale{0.02, 0.1, 1.0e6, 0.02, 0.1, 10.0, 1.0e5};
constexpr State kInvScale{1 / 0.02, 1 / 0.1, 1 / 1.0e6, 1 / 0.02, 1 / 0.1, 1 / 10.0, 1 / 1.0e5};

struct Loop {
  const TruePlant& plant;
  model::Coefficients nominal;
  std::array<double, 4> L;
  rt::BacksteppingGains gains;
  rt::Reference reference;
  std::size_t* rhs_count;

  rt::BacksteppingTerms control(const State& x, double t) const noexcept {
    return rt::backstepping_law(nominal, gains, {x[3], x[4], x[5], x[6]}, reference.at(t));
  }

  void operator()(const State& q, State& dq, double t) const noexcept {
    ++*rhs_count;
    State x;
    for (int i = 0; i < 7; ++i) x[i] = q[i] * kScale[i];
    const double u = control(x, t).u_mA;
    const PlantState dx = plant.derivative({x[0], x[1], x[2]}, u, t);
    const auto dz = rt::hgeso_derivative(nominal, L, {x[3], x[4], x[5], x[6]}, x[0], u);
    for (int i = 0; i < 3; ++i) dq[i] = dx[i] * kInvScale[i];
    for (int i = 0; i < 4; ++i) dq[3 + i] = dz[i] * kInvScale[3 + i];
  }
};

std::string describe(double t, const State& x) {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "t = %.6g s, state x1 = %.6g m, x2 = %.6g m/s, x3 = %.6g Pa, z_hat = (%.6g, %.6g, %.6g, %.6g)", t,
                x[0], x[1], x[2], x[3], x[4], x[5], x[6]);
  return buf;
}

// nullptr if the unscaled state is admissible, else the reason (checked after every step).
const char* check(const State& x, double stroke_m, double Ps) noexcept {
  for (double v : x) {
    if (!std::isfinite(v)) return "state is not finite";
  }
  if (std::abs(x[0]) > stroke_m) return "piston left the stroke (|x1| > stroke_m)";
  if (std::abs(x[2]) >= Ps) return "|P_L| reached the supply pressure P_s";
  return nullptr;
}

}  // namespace

RunResult simulate_continuous(const ContinuousLoopSpec& spec, const ContinuousSimParams& sim, SampleSink* rows) {
  for (const std::string& e : {spec.nominal.validate("nominal."), spec.true_params.validate("true_params."),
                               spec.friction.validate("friction."), spec.load.validate("load."),
                               spec.observer.validate("observer."), spec.controller.validate("controller."),
                               spec.reference.validate("reference."), sim.validate()}) {
    if (!e.empty()) throw std::invalid_argument(e);
  }
  for (double v : spec.x0) {
    if (!std::isfinite(v)) throw std::invalid_argument("x0: the initial state must be finite");
  }
  if (std::abs(spec.x0[0]) > sim.stroke_m) throw std::invalid_argument("x0: |x1(0)| must be <= stroke_m");
  if (std::abs(spec.x0[2]) >= spec.true_params.Ps_Pa) {
    throw std::invalid_argument("x0: the initial load pressure |P_L(0)| must be < the true plant's P_s");
  }
  const TruePlant plant(spec.true_params, spec.friction, spec.load);
  RunResult result;
  Loop loop{plant, model::derive_coefficients(spec.nominal), spec.observer.injection(), spec.controller,
            rt::Reference(spec.reference), &result.stats.rhs_evaluations};
  const double Ps_true = spec.true_params.Ps_Pa;

  State x0{spec.x0[0], spec.x0[1], spec.x0[2], spec.x0[0], 0.0, 0.0, 0.0};
  State q;
  for (int i = 0; i < 7; ++i) q[i] = x0[i] * kInvScale[i];

  result.trace.reserve(static_cast<std::size_t>(sim.output_rows()) + 1);  // one row spare, as before
  if (rows) rows->begin(0.0, (sim.output_rows() - 1.0) * sim.output_interval_s);
  auto record = [&](double t, const State& qs) {
    State x;
    for (int i = 0; i < 7; ++i) x[i] = qs[i] * kScale[i];
    const auto terms = loop.control(x, t);
    const auto z = plant.normal_form({x[0], x[1], x[2]}, terms.u_mA, t, loop.nominal);
    TraceRow r;
    r.t = t;
    r.x1d = loop.reference.at(t).r;
    r.x1 = x[0];
    r.x2 = x[1];
    r.x3 = x[2];
    r.u = terms.u_mA;
    r.z1 = z[0];
    r.z2 = z[1];
    r.z3 = z[2];
    r.z4 = z[3];
    r.z1_hat = x[3];
    r.z2_hat = x[4];
    r.z3_hat = x[5];
    r.z4_hat = x[6];
    r.k_d = terms.k_d;
    r.y = x[0];
    result.trace.push_back(r);
    if (rows) rows->sample(r);
  };

  State x_stop{};
  const OdeTolerances tol{sim.rel_tol, sim.abs_tol, 1e-6};
  RunBudget budget(sim.max_steps_per_s, sim.max_wall_time_s, sim.duration_s);
  std::size_t steps = 0;  // stop() runs once per integrator step (dopri5: accepted; CVODE: internal)
  auto stop = [&](double t, const State& qs) {
    for (int i = 0; i < 7; ++i) x_stop[i] = qs[i] * kScale[i];
    const char* why = check(x_stop, sim.stroke_m, Ps_true);
    if (!why && !budget.exhausted(++steps)) return false;
    result.status = RunStatus::Diverged;
    result.message = std::string("simulation stopped: ") + (why ? why : budget.message().c_str()) + " at " +
                     describe(t, x_stop);
    return true;
  };
  if (sim.integrator == ContinuousIntegrator::Dopri5) {
    result.stats.steps = integrate_dense<7>(loop, q, sim.duration_s, sim.output_interval_s, tol, record, stop).steps;
    return result;
  }
  State q_failed{};
  const CvodeStats cs =
      integrate_dense_cvode<7>(loop, q, sim.duration_s, sim.output_interval_s, tol, sim.cvode, record, stop, q_failed);
  result.stats.steps = cs.steps;
  result.stats.rejected_steps = cs.error_test_failures + cs.convergence_failures;
  if (cs.flag < 0) {
    for (int i = 0; i < 7; ++i) x_stop[i] = q_failed[i] * kScale[i];
    result.status = RunStatus::Diverged;
    result.message = "simulation stopped: the integrator CVODE failed (" + cs.flag_name + ") at " +
                     describe(cs.t_failed, x_stop) + (cs.solver_message.empty() ? "" : "; CVODE: " + cs.solver_message);
  }
  return result;
}

}  // namespace ehs::sim

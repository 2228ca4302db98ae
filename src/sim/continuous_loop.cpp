// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/sim/continuous_loop.hpp"

#include "ode.hpp"
#include "ode_cvode.hpp"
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

// The plant's part of the closed loop: P states, their scales, the right-hand side under the
// current u, the row's plant columns and the admissibility check.
struct LoadPressureModel {
  static constexpr std::size_t P = 3;
  static constexpr std::array<double, P> kScale{0.02, 0.1, 1.0e6};
  static constexpr std::array<double, P> kInvScale{1 / 0.02, 1 / 0.1, 1 / 1.0e6};
  const TruePlant& plant;
  double stroke_m, Ps;
  std::array<double, P> derivative(const double* x, double u, double t) const noexcept {
    return plant.derivative({x[0], x[1], x[2]}, u, t);
  }
  void fill(TraceRow& r, const double* x, double u, double t, const model::Coefficients& nominal) const noexcept {
    const auto z = plant.normal_form({x[0], x[1], x[2]}, u, t, nominal);
    r.x3 = x[2];
    r.z1 = z[0];
    r.z2 = z[1];
    r.z3 = z[2];
    r.z4 = z[3];
  }
  const char* check(const double* x) const noexcept {
    if (std::abs(x[0]) > stroke_m) return "piston left the stroke (|x1| > stroke_m)";
    if (std::abs(x[2]) >= Ps) return "|P_L| reached the supply pressure P_s";
    return nullptr;
  }
  std::string describe(const double* x) const {
    char buf[128];
    std::snprintf(buf, sizeof buf, "x1 = %.6g m, x2 = %.6g m/s, x3 = %.6g Pa", x[0], x[1], x[2]);
    return buf;
  }
};

struct TwoChamberModel {
  static constexpr std::size_t P = 4;
  static constexpr std::array<double, P> kScale{0.02, 0.1, 1.0e6, 1.0e6};
  static constexpr std::array<double, P> kInvScale{1 / 0.02, 1 / 0.1, 1 / 1.0e6, 1 / 1.0e6};
  const TwoChamberPlant& plant;
  double limit_m;  // |x| beyond which the end stop failed
  std::array<double, P> derivative(const double* x, double u, double t) const noexcept {
    return plant.derivative<false>({x[0], x[1], x[2], x[3]}, u, t);
  }
  void fill(TraceRow& r, const double* x, double u, double t, const model::Coefficients& nominal) const noexcept {
    const ChamberState c{x[0], x[1], x[2], x[3]};
    const auto z = plant.normal_form(c, u, t, nominal);
    ChamberFlows f;
    (void)plant.derivative<false>(c, u, t, &f);
    r.x3 = plant.load_pressure_Pa(c);
    r.z1 = z[0];
    r.z2 = z[1];
    r.z3 = z[2];
    r.z4 = z[3];
    r.p_A = x[2];
    r.p_B = x[3];
    r.F_stop = f.F_stop;
  }
  const char* check(const double* x) const noexcept {
    if (std::abs(x[0]) > limit_m) return "piston went through an end stop (|x| > L/2 + stop margin)";
    return nullptr;
  }
  std::string describe(const double* x) const {
    char buf[160];
    std::snprintf(buf, sizeof buf, "x = %.6g m, v = %.6g m/s, p_A = %.6g Pa, p_B = %.6g Pa", x[0], x[1], x[2], x[3]);
    return buf;
  }
};

template <class Model>
struct Loop {
  static constexpr std::size_t P = Model::P, N = P + 4;
  using State = std::array<double, N>;
  static constexpr State scale() {
    State s{};
    for (std::size_t i = 0; i < P; ++i) s[i] = Model::kScale[i];
    const double obs[4] = {0.02, 0.1, 10.0, 1.0e5};
    for (std::size_t i = 0; i < 4; ++i) s[P + i] = obs[i];
    return s;
  }
  static constexpr State inv_scale() {
    State s{};
    for (std::size_t i = 0; i < P; ++i) s[i] = Model::kInvScale[i];
    const double obs[4] = {1 / 0.02, 1 / 0.1, 1 / 10.0, 1 / 1.0e5};
    for (std::size_t i = 0; i < 4; ++i) s[P + i] = obs[i];
    return s;
  }
  static constexpr State kScale = scale();
  static constexpr State kInvScale = inv_scale();

  Model model;
  model::Coefficients nominal;
  std::array<double, 4> L;
  rt::BacksteppingGains gains;
  rt::Reference reference;
  std::size_t* rhs_count;

  rt::BacksteppingTerms control(const State& x, double t) const noexcept {
    return rt::backstepping_law(nominal, gains, {x[P], x[P + 1], x[P + 2], x[P + 3]}, reference.at(t));
  }

  void operator()(const State& q, State& dq, double t) const noexcept {
    ++*rhs_count;
    State x;
    for (std::size_t i = 0; i < N; ++i) x[i] = q[i] * kScale[i];
    const double u = control(x, t).u_mA;
    const auto dx = model.derivative(x.data(), u, t);
    const auto dz = rt::hgeso_derivative(nominal, L, {x[P], x[P + 1], x[P + 2], x[P + 3]}, x[0], u);
    for (std::size_t i = 0; i < P; ++i) dq[i] = dx[i] * kInvScale[i];
    for (std::size_t i = 0; i < 4; ++i) dq[P + i] = dz[i] * kInvScale[P + i];
  }

  std::string describe(double t, const State& x) const {
    char buf[200];
    std::snprintf(buf, sizeof buf, "t = %.6g s, state ", t);
    char obs[160];
    std::snprintf(obs, sizeof obs, ", z_hat = (%.6g, %.6g, %.6g, %.6g)", x[P], x[P + 1], x[P + 2], x[P + 3]);
    return buf + model.describe(x.data()) + obs;
  }
};

template <class Model>
RunResult run_loop(const ContinuousLoopSpec& spec, const ContinuousSimParams& sim, SampleSink* rows, Model model,
                   const std::array<double, Model::P>& x0_plant) {
  using L = Loop<Model>;
  constexpr std::size_t N = L::N, P = L::P;
  using State = typename L::State;
  RunResult result;
  L loop{model, model::derive_coefficients(spec.nominal), spec.observer.injection(), spec.controller,
         rt::Reference(spec.reference), &result.stats.rhs_evaluations};

  State x0{};
  for (std::size_t i = 0; i < P; ++i) x0[i] = x0_plant[i];
  x0[P] = x0_plant[0];
  State q;
  for (std::size_t i = 0; i < N; ++i) q[i] = x0[i] * L::kInvScale[i];

  result.trace.reserve(static_cast<std::size_t>(sim.output_rows()) + 1);  // one row spare, as before
  if (rows) rows->begin(0.0, (sim.output_rows() - 1.0) * sim.output_interval_s);
  auto record = [&](double t, const State& qs) {
    State x;
    for (std::size_t i = 0; i < N; ++i) x[i] = qs[i] * L::kScale[i];
    const auto terms = loop.control(x, t);
    TraceRow r;
    r.t = t;
    r.x1d = loop.reference.at(t).r;
    r.x1 = x[0];
    r.x2 = x[1];
    r.u = terms.u_mA;
    loop.model.fill(r, x.data(), terms.u_mA, t, loop.nominal);
    r.z1_hat = x[P];
    r.z2_hat = x[P + 1];
    r.z3_hat = x[P + 2];
    r.z4_hat = x[P + 3];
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
    for (std::size_t i = 0; i < N; ++i) x_stop[i] = qs[i] * L::kScale[i];
    const char* why = nullptr;
    for (double v : x_stop) {
      if (!std::isfinite(v)) why = "state is not finite";
    }
    if (!why) why = loop.model.check(x_stop.data());
    if (!why && !budget.exhausted(++steps)) return false;
    result.status = RunStatus::Diverged;
    result.message = std::string("simulation stopped: ") + (why ? why : budget.message().c_str()) + " at " +
                     loop.describe(t, x_stop);
    return true;
  };
  if (sim.integrator == ContinuousIntegrator::Dopri5) {
    result.stats.steps = integrate_dense<N>(loop, q, sim.duration_s, sim.output_interval_s, tol, record, stop).steps;
    return result;
  }
  State q_failed{};
  const CvodeStats cs =
      integrate_dense_cvode<N>(loop, q, sim.duration_s, sim.output_interval_s, tol, sim.cvode, record, stop, q_failed);
  result.stats.steps = cs.steps;
  result.stats.rejected_steps = cs.error_test_failures + cs.convergence_failures;
  if (cs.flag < 0) {
    for (std::size_t i = 0; i < N; ++i) x_stop[i] = q_failed[i] * L::kScale[i];
    result.status = RunStatus::Diverged;
    result.message = "simulation stopped: the integrator CVODE failed (" + cs.flag_name + ") at " +
                     loop.describe(cs.t_failed, x_stop) + (cs.solver_message.empty() ? "" : "; CVODE: " + cs.solver_message);
  }
  return result;
}

}  // namespace

RunResult simulate_continuous(const ContinuousLoopSpec& spec, const ContinuousSimParams& sim, SampleSink* rows) {
  for (const std::string& e : {spec.nominal.validate("nominal."), spec.true_params.validate("true_params."),
                               spec.friction.validate("friction."), spec.load.validate("load."),
                               spec.observer.validate("observer."), spec.controller.validate("controller."),
                               spec.reference.validate("reference."), spec.true_plant.validate("true_plant."),
                               sim.validate()}) {
    if (!e.empty()) throw std::invalid_argument(e);
  }
  for (double v : spec.x0) {
    if (!std::isfinite(v)) throw std::invalid_argument("x0: the initial state must be finite");
  }
  if (std::abs(spec.x0[0]) > sim.stroke_m) throw std::invalid_argument("x0: |x1(0)| must be <= stroke_m");
  if (std::abs(spec.x0[2]) >= spec.true_params.Ps_Pa) {
    throw std::invalid_argument("x0: the initial load pressure |P_L(0)| must be < the true plant's P_s");
  }
  if (spec.true_plant.model == PlantModel::TwoChamber) {
    const TwoChamberPlant plant(spec.true_params, spec.friction, spec.load, spec.true_plant);
    const double margin = std::max(1e-3, 20.0 * plant.static_penetration_m());
    return run_loop(spec, sim, rows, TwoChamberModel{plant, plant.half_stroke_m() + margin},
                    plant.at_rest(spec.x0[0], spec.x0[1], spec.x0[2]));
  }
  const TruePlant plant(spec.true_params, spec.friction, spec.load);
  return run_loop(spec, sim, rows, LoadPressureModel{plant, sim.stroke_m, spec.true_params.Ps_Pa}, spec.x0);
}

}  // namespace ehs::sim

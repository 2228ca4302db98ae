// SPDX-License-Identifier: BSD-3-Clause
// Error-controlled integration of a fixed-size ODE with dense output, on SUNDIALS CVODE: BDF of
// variable order (1..5), Newton iteration with a dense direct linear solver and CVODE's
// difference-quotient Jacobian. The contract is integrate_dense's (ode.hpp): on_output(t, x) at
// every t = k * output_interval_s (from CVODE's interpolating polynomial, CVodeGetDky), stop(t, x)
// after every internal step. A BDF step is stable for any step size on the stiff, decaying modes,
// so the step is set by accuracy alone; dopri5's is set by its stability region (docs/
// continuous-simulation.md). CVODE runs in CV_ONE_STEP mode, one call per internal step, so its
// limit on steps per call (CVodeSetMaxNumSteps) never applies; the stop predicate is the bound.
//
// Internal to ehs::sim. No SUNDIALS type appears here.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <utility>

#include "ehs/sim/continuous_settings.hpp"
#include "ode.hpp"

namespace ehs::sim {

struct CvodeStats {
  std::size_t steps = 0;
  std::size_t rhs_evaluations = 0;       ///< including those of the difference-quotient Jacobian
  std::size_t jacobian_evaluations = 0;
  std::size_t newton_iterations = 0;
  std::size_t error_test_failures = 0;
  std::size_t convergence_failures = 0;
  int last_order = 0;
  /// CVODE's flag of the failing call (< 0), else 0; its name and CVODE's own message.
  int flag = 0;
  std::string flag_name;
  std::string solver_message;
  double t_failed = 0.0;  ///< time CVODE reached when it failed
};

namespace detail {
// The type-erased problem behind integrate_dense_cvode. rhs must not throw (it is called from C).
struct CvodeProblem {
  std::size_t n = 0;
  void* context = nullptr;
  void (*rhs)(void* context, double t, const double* x, double* dxdt) noexcept = nullptr;
  void (*output)(void* context, double t, const double* x) = nullptr;
  bool (*stop)(void* context, double t, const double* x) = nullptr;
};

/// Throws std::runtime_error only if CVODE cannot be set up (out of memory, bad settings); a
/// failure while integrating is returned in stats.flag (< 0), with the state CVODE had reached
/// in x_failed (n values).
CvodeStats integrate_dense_cvode(const CvodeProblem& problem, const double* x0, double duration_s,
                                 double output_interval_s, const OdeTolerances& tol, const CvodeSettings& settings,
                                 double* x_failed);
}  // namespace detail

/// As integrate_dense<N> (ode.hpp), on CVODE. If CVODE fails (stats.flag < 0), the run ends there
/// and x_failed holds the state it had reached at stats.t_failed.
template <std::size_t N, class Rhs, class OnOutput, class Stop>
CvodeStats integrate_dense_cvode(Rhs&& rhs, const std::array<double, N>& x0, double duration_s,
                                 double output_interval_s, const OdeTolerances& tol, const CvodeSettings& settings,
                                 OnOutput&& on_output, Stop&& stop, std::array<double, N>& x_failed) {
  using State = std::array<double, N>;
  struct Context {
    Rhs& rhs;
    OnOutput& on_output;
    Stop& stop;
    State a, b;
  } context{rhs, on_output, stop, {}, {}};
  detail::CvodeProblem p;
  p.n = N;
  p.context = &context;
  p.rhs = [](void* c, double t, const double* x, double* dxdt) noexcept {
    auto& k = *static_cast<Context*>(c);
    for (std::size_t i = 0; i < N; ++i) k.a[i] = x[i];
    k.rhs(std::as_const(k.a), k.b, t);
    for (std::size_t i = 0; i < N; ++i) dxdt[i] = k.b[i];
  };
  p.output = [](void* c, double t, const double* x) {
    auto& k = *static_cast<Context*>(c);
    for (std::size_t i = 0; i < N; ++i) k.a[i] = x[i];
    k.on_output(t, std::as_const(k.a));
  };
  p.stop = [](void* c, double t, const double* x) -> bool {
    auto& k = *static_cast<Context*>(c);
    for (std::size_t i = 0; i < N; ++i) k.a[i] = x[i];
    return k.stop(t, std::as_const(k.a));
  };
  return detail::integrate_dense_cvode(p, x0.data(), duration_s, output_interval_s, tol, settings, x_failed.data());
}

}  // namespace ehs::sim

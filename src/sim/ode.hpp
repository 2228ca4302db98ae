// SPDX-License-Identifier: BSD-3-Clause
// Internal to ehs::sim (Boost.Odeint stays out of the public headers).
// Error-controlled integration of a fixed-size ODE with dense output, on Boost.Odeint's
// Dormand-Prince 5(4) stepper. One loop for every continuous simulation in the project: it
// steps, reports every output instant (interpolated by the stepper's dense output), and lets
// the caller stop the run after any accepted step.
#pragma once

#include <array>
#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <cstddef>

namespace ehs::sim {

struct OdeTolerances {
  double rel = 1e-6;
  double abs = 1e-6;
  double initial_step_s = 1e-6;
};

struct OdeStats {
  std::size_t steps = 0;
};

/// Integrates dx/dt = rhs(x, dxdt, t) from t = 0 to `duration_s`. Calls on_output(t, x) at
/// t = k * output_interval_s for k = 0 .. floor(duration/interval), and after every accepted step
/// calls `stop(t, x)`; a true return ends the integration. Returns the number of steps.
template <std::size_t N, class Rhs, class OnOutput, class Stop>
OdeStats integrate_dense(Rhs&& rhs, const std::array<double, N>& x0, double duration_s, double output_interval_s,
                         const OdeTolerances& tol, OnOutput&& on_output, Stop&& stop) {
  namespace odeint = boost::numeric::odeint;
  using State = std::array<double, N>;
  auto stepper = odeint::make_dense_output(tol.abs, tol.rel, odeint::runge_kutta_dopri5<State>());
  stepper.initialize(x0, 0.0, tol.initial_step_s);
  const auto n_out = static_cast<std::size_t>(std::floor(duration_s / output_interval_s + 1e-9)) + 1;
  on_output(0.0, x0);
  OdeStats stats;
  std::size_t k = 1;
  State xo;
  while (k < n_out) {
    stepper.do_step(rhs);
    ++stats.steps;
    const double tc = stepper.current_time();
    for (; k < n_out; ++k) {
      const double to = static_cast<double>(k) * output_interval_s;
      if (to > tc) break;
      stepper.calc_state(to, xo);
      on_output(to, xo);
    }
    if (stop(tc, stepper.current_state())) break;
  }
  return stats;
}

}  // namespace ehs::sim

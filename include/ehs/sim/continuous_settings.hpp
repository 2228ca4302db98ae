// SPDX-License-Identifier: BSD-3-Clause
// Settings of the continuous-time loop (continuous_loop.hpp): duration, tolerances, output
// interval, integrator. Free of Boost and SUNDIALS, so that file formats and bindings can use
// them without either.
#pragma once

#include <cstdint>
#include <limits>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

namespace ehs::sim {

// Defaults tuned on the paper's fig1 and fig3 loops (docs/continuous-simulation.md): the loop's
// Jacobian moves with k_d = k4 sqrt(d_hat^2 + v), and with CVODE's defaults (Jacobian every 51
// steps, Newton matrix every 20) the stale Newton matrix costs error-test failures at order 1
// (fig1 at tol 1e-6: 5991 steps, 1435 rejected). Re-factoring every step (a 7x7 LU) and a fresh
// difference-quotient Jacobian every 5 steps: 1928 steps, 160 rejected. CVODE's stability limit
// detection takes the order down where BDF4/5 would be bounded by stability rather than accuracy
// (the loop's lightly damped pair): 1761 steps, and fewer on every paper scenario.
/// The solver of CVODE's Newton systems (the dense n x n Newton matrix): EigenLu, Eigen's
/// partial-pivoting LU (fixed-size for the 7 states of the loop); SundialsDense, SUNDIALS' own
/// SUNLinSol_Dense. Same algorithm, different rounding and speed (docs/continuous-simulation.md).
enum class CvodeLinearSolver { EigenLu, SundialsDense };

struct CvodeSettings {
  std::int64_t max_order = 5;                 ///< highest BDF order, 1..5
  double max_step_s = 0.0;                    ///< bound on the internal step; 0: none
  double initial_step_s = 0.0;                ///< 0: CVODE estimates it
  std::int64_t max_nonlinear_iterations = 3;  ///< Newton iterations per step (CVODE's default)
  std::int64_t jacobian_every_steps = 5;      ///< re-evaluate the Jacobian at least this often (CVODE: 51)
  std::int64_t setup_every_steps = 1;         ///< re-factor the Newton matrix at least this often (CVODE: 20)
  bool stability_limit_detection = true;      ///< CVODE's STALD (CVodeSetStabLimDet)
  CvodeLinearSolver linear_solver = CvodeLinearSolver::EigenLu;

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.integer(self.max_order, {"max_order", "-", "highest BDF order"}, closed(1.0, 5.0));
    v.number(self.max_step_s, {"max_step_s", "s", "bound on CVODE's internal step (0 = none)"}, non_negative());
    v.number(self.initial_step_s, {"initial_step_s", "s", "CVODE's first step (0 = estimated by CVODE)"}, non_negative());
    v.integer(self.max_nonlinear_iterations, {"max_nonlinear_iterations", "-", "Newton iterations per step"},
              closed(1.0, 1000.0));
    v.integer(self.jacobian_every_steps,
              {"jacobian_every_steps", "-", "re-evaluate the difference-quotient Jacobian at least this often"},
              closed(1.0, 1e9));
    v.integer(self.setup_every_steps, {"setup_every_steps", "-", "re-factor the Newton matrix at least this often"},
              closed(1.0, 1e9));
    v.flag(self.stability_limit_detection,
           {"stability_limit_detection", "-",
            "CVODE's BDF stability limit detection: lower the order where the step is bounded by stability, not "
            "accuracy"});
    v.choice(self.linear_solver,
             {"linear_solver", "-",
              "solver of the Newton systems: eigen_lu (Eigen's LU, fixed-size) or sundials_dense (SUNLinSol_Dense)"},
             Choices<CvodeLinearSolver>{{{"eigen_lu", CvodeLinearSolver::EigenLu},
                                         {"sundials_dense", CvodeLinearSolver::SundialsDense}}});
  }
};

/// Dopri5: Boost.Odeint's Dormand-Prince 5(4), explicit; its step is bounded by stability.
/// CvodeBdf: SUNDIALS CVODE, BDF orders 1..5, Newton with a dense LU and a difference-quotient
/// Jacobian; its step is bounded by accuracy only.
enum class ContinuousIntegrator { Dopri5, CvodeBdf };

struct ContinuousSimParams {
  double duration_s = 4.0;
  double rel_tol = 1e-6;          ///< relative tolerance of the error control
  double abs_tol = 1e-6;          ///< absolute tolerance on the *scaled* state (see scales)
  double output_interval_s = 1e-3;
  double stroke_m = 0.043;        ///< |x1| beyond this stops the run
  ContinuousIntegrator integrator = ContinuousIntegrator::Dopri5;
  CvodeSettings cvode;            ///< used when integrator = CvodeBdf
  /// Budgets (RunBudget, run_budget.hpp): spending the step or wall-time budget stops the run
  /// (status Diverged); more than max_trace_rows output rows are refused by validate(). In a
  /// sampled run the same settings bound the integration between samples and the samples kept.
  double max_steps_per_s = 1.0e6;
  double max_wall_time_s = 300.0;  ///< inf: none
  std::int64_t max_trace_rows = 1'000'000;

  /// The settings a scenario gives (stroke_m comes from the axis settings).
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.number(self.duration_s, {"duration_s", "s", "simulated time"}, positive());
    v.number(self.rel_tol, {"rel_tol", "-", "relative tolerance of the error-controlled integration"}, open(0.0, 1.0));
    v.number(self.abs_tol, {"abs_tol", "-", "absolute tolerance on the scaled state (docs/continuous-simulation.md)"},
             positive());
    v.number(self.output_interval_s, {"output_interval_s", "s",
                                 "interval between rows of trace.csv (sampled mode: a whole multiple of "
                                 "axis.sample_time_s; the metrics always use every sample)"},
             positive("<= duration_s"));
    v.choice(self.integrator, {"integrator", "-",
                          "continuous mode: dopri5 (explicit RK, odeint) or cvode_bdf (implicit BDF, SUNDIALS CVODE); "
                          "docs/continuous-simulation.md"},
             Choices<ContinuousIntegrator>{{{"dopri5", ContinuousIntegrator::Dopri5},
                                            {"cvode_bdf", ContinuousIntegrator::CvodeBdf}}});
    v.number(self.max_steps_per_s, {"max_steps_per_s", "1/s",
                               "step budget: the run stops (exit 3) after more than this many integrator steps "
                               "(accepted and rejected) per simulated second, plus 1000"},
             positive());
    v.number(self.max_wall_time_s, {"max_wall_time_s", "s",
                               "wall-time budget: the run stops (exit 3) when its integration takes longer than this"},
             {0.0, std::numeric_limits<double>::infinity(), false, true, true, ""});
    v.integer(self.max_trace_rows, {"max_trace_rows", "-",
                               "trace budget: a run with more output rows (sampled mode: samples) than this is "
                               "refused before it starts"},
              closed(1.0, 1e8));
    v.section(self.cvode, {"cvode", "-",
                      "CVODE's settings (continuous mode, integrator = cvode_bdf), docs/continuous-simulation.md"});
  }
  /// Empty if valid; else the first problem naming prefix + the field, the rule and the value.
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
  /// The rows of the trace: one at t = 0 and every output_interval_s up to duration_s (the
  /// integrators' own count, src/sim/ode.hpp / src/sim/ode_cvode.hpp).
  [[nodiscard]] double output_rows() const noexcept;
};

}  // namespace ehs::sim

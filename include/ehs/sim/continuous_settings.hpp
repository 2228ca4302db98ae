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
// difference-quotient Jacobian every 5 steps: 1928 steps, 160 rejected.
struct CvodeSettings {
  int max_order = 5;                 ///< highest BDF order, 1..5
  double max_step_s = 0.0;           ///< bound on the internal step; 0: none
  double initial_step_s = 0.0;       ///< 0: CVODE estimates it
  int max_nonlinear_iterations = 3;  ///< Newton iterations per step (CVODE's default)
  long jacobian_every_steps = 5;     ///< re-evaluate the Jacobian at least this often (CVODE: 51)
  long setup_every_steps = 1;        ///< re-factor the Newton matrix at least this often (CVODE: 20)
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

  /// The settings a scenario gives (stroke_m comes from the axis settings, cvode from its defaults).
  template <class V>
  void describe(V& v) {
    using namespace param;
    v.number(duration_s, {"duration_s", "s", "simulated time"}, positive());
    v.number(rel_tol, {"rel_tol", "-", "relative tolerance of the error-controlled integration"}, open(0.0, 1.0));
    v.number(abs_tol, {"abs_tol", "-", "absolute tolerance on the scaled state (docs/continuous-simulation.md)"},
             positive());
    v.number(output_interval_s, {"output_interval_s", "s",
                                 "interval between rows of trace.csv (sampled mode: a whole multiple of "
                                 "axis.sample_time_s; the metrics always use every sample)"},
             positive("<= duration_s"));
    v.choice(integrator, {"integrator", "-",
                          "continuous mode: dopri5 (explicit RK, odeint) or cvode_bdf (implicit BDF, SUNDIALS CVODE); "
                          "docs/continuous-simulation.md"},
             Choices<ContinuousIntegrator>{{{"dopri5", ContinuousIntegrator::Dopri5},
                                            {"cvode_bdf", ContinuousIntegrator::CvodeBdf}}});
    v.number(max_steps_per_s, {"max_steps_per_s", "1/s",
                               "step budget: the run stops (exit 3) after more than this many integrator steps "
                               "(accepted and rejected) per simulated second, plus 1000"},
             positive());
    v.number(max_wall_time_s, {"max_wall_time_s", "s",
                               "wall-time budget: the run stops (exit 3) when its integration takes longer than this"},
             {0.0, std::numeric_limits<double>::infinity(), false, true, true, ""});
    v.integer(max_trace_rows, {"max_trace_rows", "-",
                               "trace budget: a run with more output rows (sampled mode: samples) than this is "
                               "refused before it starts"},
              closed(1.0, 1e8));
  }
  /// Empty if valid; else the first problem naming prefix + the field, the rule and the value.
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
};

}  // namespace ehs::sim

// Continuous-time closed loop: true plant + HGESO (38) + controller (55) integrated as one ODE
// of 7 states, x = (x1, x2, x3) and z_hat = (z1_hat .. z4_hat). The loop is stiff (k_d reaches
// 1e5 rad/s) and its right-hand side switches with sgn(u). Two error-controlled integrators:
// Boost.Odeint's dopri5 (explicit, the default) and SUNDIALS CVODE's BDF (implicit, stiff-capable);
// docs/continuous-simulation.md compares them. The state is scaled per component so that one
// tolerance means the same for a position in metres and a pressure in pascals.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/backstepping.hpp"
#include "ehs/rt/hgeso.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/sim/ode_cvode.hpp"
#include "ehs/sim/recorder.hpp"
#include "ehs/sim/true_plant.hpp"

namespace ehs::sim {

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
  /// Budgets (RunBudget, ode.hpp): spending the step or wall-time budget stops the run
  /// (status Diverged); more than max_trace_rows output rows are refused by validate().
  double max_steps_per_s = 1.0e6;
  double max_wall_time_s = 300.0;  ///< inf: none
  std::int64_t max_trace_rows = 1'000'000;
  [[nodiscard]] std::string validate() const;
};

/// Everything a continuous closed-loop run needs. The controller and observer use `nominal`.
struct ContinuousLoopSpec {
  model::PlantParams nominal;
  model::PlantParams true_params;
  FrictionParams friction;
  LoadParams load;
  rt::HgesoGains observer;
  rt::BacksteppingGains controller;
  rt::ReferenceParams reference;
  PlantState x0{0.0, 0.0, 0.0};  ///< NOTES item 6; the observer starts at (y(0), 0, 0, 0)
};

/// Runs the loop; throws std::invalid_argument on invalid settings (at setup only).
/// Divergence (non-finite state, stroke exceeded, |P_L| >= P_s) ends the run with
/// result.status = Diverged and a message naming the time and the state; so does a failure of
/// CVODE (the message names its flag, e.g. CV_CONV_FAILURE).
[[nodiscard]] RunResult simulate_continuous(const ContinuousLoopSpec& spec, const ContinuousSimParams& sim);

}  // namespace ehs::sim

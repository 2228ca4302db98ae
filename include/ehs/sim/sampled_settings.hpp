// SPDX-License-Identifier: BSD-3-Clause
// Settings of the integration between samples of the sampled-data loop (sampled_loop.hpp).
// Free of Boost, so that file formats and bindings can use them without it.
#pragma once

#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

namespace ehs::sim {

/// Largest fieldbus delay between the controller and the valve, in samples (sim.delay_samples).
inline constexpr int kMaxDelaySamples = 1000;

/// Embedded Runge-Kutta pair used between samples. Fehlberg 7(8) (13 stages) usually covers a
/// 1 ms interval in one step at the default tolerance; Dormand-Prince 5(4) (6 stages, FSAL)
/// needs 2-4 there. Both are error controlled; Dopri5 serves as an independent cross-check.
enum class SampledIntegrator { Fehlberg78, Dopri5 };

/// Error control of the integration between samples, on the scaled state (see kSampledScale):
/// a step is accepted when every |error_i| <= abs_tol + rel_tol (|q_i| + dt |dq_i/dt|).
struct SampledIntegration {
  SampledIntegrator method = SampledIntegrator::Fehlberg78;
  double rel_tol = 1e-6;
  double abs_tol = 1e-6;   ///< on the scaled state: 1e-6 is 20 nm, 0.1 um/s, 1 Pa, 10 uA per step
  double initial_step_s = 1e-4;
  /// Budgets (RunBudget, run_budget.hpp) over the whole run: spending one stops it (status Diverged).
  double max_steps_per_s = 1.0e6;
  double max_wall_time_s = 300.0;  ///< inf: none
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
};

}  // namespace ehs::sim

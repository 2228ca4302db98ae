// SPDX-License-Identifier: BSD-3-Clause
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
#include <string_view>

#include <vector>

#include "ehs/model/plant_params.hpp"
#include "ehs/rt/backstepping.hpp"
#include "ehs/rt/hgeso.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/sim/continuous_settings.hpp"
#include "ehs/sim/recorder.hpp"
#include "ehs/sim/true_plant.hpp"
#include "ehs/sim/two_chamber.hpp"

namespace ehs::sim {


/// Everything a continuous closed-loop run needs. The controller and observer use `nominal`.
struct ContinuousLoopSpec {
  model::PlantParams nominal;
  model::PlantParams true_params;
  FrictionParams friction;
  LoadParams load;
  rt::HgesoGains observer;
  rt::BacksteppingGains controller;
  rt::ReferenceParams reference;
  PlantState x0{0.0, 0.0, 0.0};  ///< docs/paper-deviations.md item 6; the observer starts at (y(0), 0, 0, 0)
  TruePlantSettings true_plant;   ///< which plant is simulated (the two-chamber plant: spool ideal, order 0)
};

/// Runs the loop; throws std::invalid_argument on invalid settings (at setup only).
/// Divergence (non-finite state, stroke exceeded, |P_L| >= P_s) ends the run with
/// result.status = Diverged and a message naming the time and the state; so does a failure of
/// CVODE (the message names its flag, e.g. CV_CONV_FAILURE). `rows`, if given, gets every output
/// row as it is recorded into result.trace (begin(0, last planned output time) first), e.g. to
/// format trace.csv while the run goes.
[[nodiscard]] RunResult simulate_continuous(const ContinuousLoopSpec& spec, const ContinuousSimParams& sim,
                                            SampleSink* rows = nullptr);

}  // namespace ehs::sim

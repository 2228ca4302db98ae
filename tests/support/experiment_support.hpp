// SPDX-License-Identifier: BSD-3-Clause
// The emulated 1 kHz experiment of the tests: the paper's uncertainty pattern on the simulated
// plant (docs/paper-deviations.md item 5), friction (33), F_L = 1000 N from t = 0, and the rig's
// 12-bit position ADC over +-43 mm.
#pragma once

#include "ehs/model/plant_params.hpp"
#include "ehs/sim/sampled_loop.hpp"

namespace ehs::test {

inline sim::SampledLoopSpec emulated_experiment(double duration_s) {
  sim::SampledLoopSpec s;
  s.nominal = model::PlantParams{};
  s.true_params = sim::paper_uncertainty_pattern().apply(model::PlantParams{});
  s.friction = sim::FrictionParams{};  // (33), the paper's values
  s.load = sim::LoadParams{};          // F_L = 1000 N from t = 0
  s.duration_s = duration_s;
  s.position_sensor.adc_bits = 12;
  s.position_sensor.adc_min_m = -0.043;
  s.position_sensor.adc_max_m = 0.043;
  return s;
}

}  // namespace ehs::test

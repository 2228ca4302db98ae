// SPDX-License-Identifier: BSD-3-Clause
// The paper's emulated experiment at 1 kHz, through the C++ API: the proposed
// controller (HgesoBacksteppingController, default settings) on the sampled-data simulator with
// the docs/paper-deviations.md item 5 plant (m +20 %, k -20 %, b -20 %, beta_e -20 %, V_t +20 %, C_d -20 %, w -20 %),
// friction (33) with the paper's values, F_L = 1000 N, Ts = 1 ms and a 12-bit ADC over +-0.043 m.
//   0.02 sin(pi t), 4 s:   steady peak error (max |x1 - x1d| over the second half) <= 25 um
//   0.02 sin(4 pi t), 2 s: <= 200 um
// The numbers and what was tried to reach them are in docs/realtime-core.md.
#include <gtest/gtest.h>

#include <cstdio>

#include "ehs/analysis/metrics.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/sim/sampled_loop.hpp"
#include "support/experiment_support.hpp"

using namespace ehs;

namespace {

using test::emulated_experiment;

struct Result {
  double steady_peak_m;
  double max_current_mA;
  std::size_t saturated;
};

Result run(double frequency_Hz, double duration_s) {
  rt::HgesoControllerParams p;  // defaults: Ts 1 ms, omega_o 2000 rad/s, kappa 0.5, lead 0.5
  p.reference.amplitude_m = 0.02;
  p.reference.frequency_Hz = frequency_Hz;
  rt::HgesoBacksteppingController c(p);
  const sim::RunResult r = sim::simulate_sampled(emulated_experiment(duration_s), c);
  EXPECT_EQ(r.status, sim::RunStatus::Completed) << r.message;
  EXPECT_EQ(r.stats.rejected_samples, 0u);
  const analysis::TrackingMetrics m = analysis::tracking_metrics(r.trace);
  std::printf("[ experiment_1khz ] 0.02 sin(2 pi %.1f t), %.0f s: steady peak %.1f um, rms %.1f um, max |u| %.1f mA, "
              "%zu saturated samples\n",
              frequency_Hz, duration_s, m.steady_peak_error_m * 1e6, m.steady_rms_error_m * 1e6, m.max_abs_current_mA,
              r.stats.saturated_samples);
  return {m.steady_peak_error_m, m.max_abs_current_mA, r.stats.saturated_samples};
}

}  // namespace

TEST(Experiment1kHz, SlowSineSteadyPeakErrorWithin25um) {
  const Result r = run(0.5, 4.0);
  EXPECT_LE(r.steady_peak_m, 25e-6);
  EXPECT_LE(r.max_current_mA, 50.0);
}

TEST(Experiment1kHz, FastSineSteadyPeakErrorWithin200um) {
  const Result r = run(2.0, 2.0);
  EXPECT_LE(r.steady_peak_m, 200e-6);
  EXPECT_LE(r.max_current_mA, 50.0);
}

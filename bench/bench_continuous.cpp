// SPDX-License-Identifier: BSD-3-Clause
// Wall time of the paper's continuous-time scenarios: fig1 (4 s simulated) and fig3
// (2 s simulated), at the tolerance of the scenario files, with the steady peak error as a
// counter so that speed is never quoted without its accuracy. Also the same runs at a tenfold
// tighter tolerance, for the accuracy comparison (the steady peak error must move < 1 %). Each
// run with dopri5 (the default) and with CVODE's BDF (sim.integrator = "cvode_bdf"); the CVODE
// runs also report Jacobian evaluations. The cvode_recorded_* runs use the CVODE configuration the
// regression test's metrics were recorded with (sim.cvode.linear_solver = "sundials_dense",
// stability_limit_detection = false), for the comparison with the defaults. fig4: CVODE only.
// docs/continuous-simulation.md has the numbers.
//
//   build/bin/bench_continuous --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>

#include "ehs/analysis/metrics.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/sim/continuous_loop.hpp"

namespace {

using ehs::sim::ContinuousIntegrator;

void run(benchmark::State& state, const std::string& file, double tighten, ContinuousIntegrator integrator,
         bool recorded_cvode = false) {
  const auto s = ehs::scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/paper/" + file);
  const auto spec = ehs::scenario::continuous_spec(s);
  auto sim = ehs::scenario::continuous_sim(s);
  sim.rel_tol /= tighten;
  sim.abs_tol /= tighten;
  sim.integrator = integrator;
  if (recorded_cvode) {
    sim.cvode.linear_solver = ehs::sim::CvodeLinearSolver::SundialsDense;
    sim.cvode.stability_limit_detection = false;
  }
  ehs::sim::RunResult r;
  for (auto _ : state) {
    r = ehs::sim::simulate_continuous(spec, sim);
    benchmark::DoNotOptimize(r.trace.data());
  }
  const auto m = ehs::analysis::tracking_metrics(r.trace);
  state.counters["steady_peak_um"] = m.steady_peak_error_m * 1e6;
  state.counters["steps"] = static_cast<double>(r.stats.steps);
  state.counters["rhs_evals"] = static_cast<double>(r.stats.rhs_evaluations);
}

}  // namespace

constexpr auto kDopri5 = ContinuousIntegrator::Dopri5;
constexpr auto kCvode = ContinuousIntegrator::CvodeBdf;
#define EHS_BENCH(name, ...) BENCHMARK_CAPTURE(run, name, __VA_ARGS__)->Unit(benchmark::kMillisecond)->MinTime(1.0)

EHS_BENCH(fig1_sine_4s, "fig1_sine.toml", 1.0, kDopri5);
EHS_BENCH(fig3_fast_sine_2s, "fig3_fast_sine.toml", 1.0, kDopri5);
EHS_BENCH(fig1_sine_4s_tol_div10, "fig1_sine.toml", 10.0, kDopri5);
EHS_BENCH(fig3_fast_sine_2s_tol_div10, "fig3_fast_sine.toml", 10.0, kDopri5);
EHS_BENCH(cvode_fig1_sine_4s, "fig1_sine.toml", 1.0, kCvode);
EHS_BENCH(cvode_fig3_fast_sine_2s, "fig3_fast_sine.toml", 1.0, kCvode);
EHS_BENCH(cvode_fig1_sine_4s_tol_div10, "fig1_sine.toml", 10.0, kCvode);
EHS_BENCH(cvode_fig3_fast_sine_2s_tol_div10, "fig3_fast_sine.toml", 10.0, kCvode);
EHS_BENCH(cvode_fig4_step_4s, "fig4_step.toml", 1.0, kCvode);
EHS_BENCH(cvode_recorded_fig1_sine_4s, "fig1_sine.toml", 1.0, kCvode, true);
EHS_BENCH(cvode_recorded_fig3_fast_sine_2s, "fig3_fast_sine.toml", 1.0, kCvode, true);
EHS_BENCH(cvode_recorded_fig4_step_4s, "fig4_step.toml", 1.0, kCvode, true);

BENCHMARK_MAIN();

// SPDX-License-Identifier: BSD-3-Clause
// The two-chamber plant's cost beside the load-pressure model (6) on the same scenarios
// (docs/fidelity.md, "Speed"): 10 s of experiment_1khz at 1 kHz (sampled, Fehlberg 7(8)), and the
// continuous fig1 (CVODE BDF). The two-chamber runs use the plant's default settings (the paper's
// valve sizing, volumes varying with the stroke, no air) and, as `twochamber_effects`, every effect
// of `ehs effects`' "all together" row. Goal: at most 3x the load-pressure model's time.
//
//   build/bin/bench_two_chamber --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "ehs/studies/runner.hpp"
#include "ehs/scenario/scenario.hpp"

namespace {

std::vector<ehs::scenario::Override> all_effects() {
  return {{"true_plant.model", "two_chamber"},  {"actuator.spool.order", "2"},
          {"actuator.spool.bandwidth_Hz", "100"}, {"true_plant.fluid.air_fraction", "0.005"},
          {"true_plant.cylinder.hose_volume_A_m3", "1.55e-5"}, {"true_plant.cylinder.hose_volume_B_m3", "1.55e-5"},
          {"true_plant.valve.lap_PA", "0.02"}, {"true_plant.valve.lap_BT", "0.02"},
          {"true_plant.valve.lap_PB", "0.02"}, {"true_plant.valve.lap_AT", "0.02"},
          {"uncertainty.area_ratio", "-0.4"}, {"sim.delay_samples", "1"}};
}

void run(benchmark::State& state, const std::string& file, std::vector<ehs::scenario::Override> o) {
  const auto s = ehs::scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/paper/" + file, o);
  ehs::studies::RunOptions options;
  options.keep_trace = false;
  ehs::studies::RunOutcome r;
  for (auto _ : state) {
    r = ehs::studies::run_scenario(s, options);
    if (r.result.status != ehs::sim::RunStatus::Completed) {
      state.SkipWithError(r.result.message.c_str());
      return;
    }
    benchmark::DoNotOptimize(r.metrics);
  }
  state.counters["steady_peak_um"] = r.metrics.steady_peak_error_m * 1e6;
  state.counters["steps"] = static_cast<double>(r.result.stats.steps);
  state.counters["rhs_evals"] = static_cast<double>(r.result.stats.rhs_evaluations);
}

const std::vector<ehs::scenario::Override> kLoadPressure{{"sim.duration_s", "10"}};
const std::vector<ehs::scenario::Override> kTwoChamber{{"sim.duration_s", "10"}, {"true_plant.model", "two_chamber"}};
std::vector<ehs::scenario::Override> with_effects() {
  auto o = all_effects();
  o.push_back({"sim.duration_s", "10"});
  return o;
}

}  // namespace

#define EHS_BENCH(name, ...) BENCHMARK_CAPTURE(run, name, __VA_ARGS__)->Unit(benchmark::kMillisecond)->MinTime(1.0)
EHS_BENCH(sampled10s_loadpressure, "experiment_1khz.toml", kLoadPressure);
EHS_BENCH(sampled10s_twochamber, "experiment_1khz.toml", kTwoChamber);
EHS_BENCH(sampled10s_twochamber_effects, "experiment_1khz.toml", with_effects());
EHS_BENCH(fig1_loadpressure, "fig1_sine.toml", std::vector<ehs::scenario::Override>{});
EHS_BENCH(fig1_twochamber, "fig1_sine.toml", std::vector<ehs::scenario::Override>{{"true_plant.model", "two_chamber"}});

BENCHMARK_MAIN();

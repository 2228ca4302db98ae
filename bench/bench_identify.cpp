// SPDX-License-Identifier: BSD-3-Clause
// ehs identify's fit (identify::fit_model6) of a 20 s, 1 kHz excitation log of experiment_1khz_fast's
// axis (the default chirp, 12-bit ADC plus 2 um position noise, 20 kPa pressure noise), one thread.
// Goal (docs/identification.md): <= 10 s per identification on one core. The log is made once,
// outside the timing; each iteration is one identification (every candidate start, both passes).
//   build/bin/bench_identify --benchmark_repetitions=5
#include <benchmark/benchmark.h>

#include <string>

#include "ehs/identify/excitation.hpp"
#include "ehs/identify/identify.hpp"

namespace {

void BM_Identify20s(benchmark::State& state) {
  ehs::scenario::Scenario s =
      ehs::scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/paper/experiment_1khz_fast.toml");
  s.sensors.position.noise_std_m = 2e-6;
  s.sensors.pressure.noise_std_Pa = 2e4;
  ehs::identify::ExcitationSettings e;
  e.duration_s = 20.0;
  e.log_pressure = state.range(0) != 0;
  const ehs::identify::ExcitationRun run = ehs::identify::run_excitation(s, e);
  ehs::identify::FitOptions o;
  o.max_relative_std_error = 1.0;  // the position-only log's a1 is the weakest group: time it anyway
  std::size_t iterations = 0;
  for (auto _ : state) {
    const auto id = ehs::identify::identify_axis(run.log, s, o, "bench");
    iterations = id.fit.iterations;
    benchmark::DoNotOptimize(id.fit.groups.data());
  }
  state.counters["rows"] = static_cast<double>(run.log.size());
  state.counters["lm_iterations"] = static_cast<double>(iterations);
}

BENCHMARK(BM_Identify20s)
    ->ArgNames({"pressure"})
    ->Arg(1)
    ->Arg(0)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace
BENCHMARK_MAIN();

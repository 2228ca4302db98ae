// SPDX-License-Identifier: BSD-3-Clause
// ehs identify's fit (identify::fit_model6) of a 20 s, 1 kHz excitation log of experiment_1khz_fast's
// axis (the default chirp, 12-bit ADC plus 2 um position noise, 20 kPa pressure noise), one thread;
// and of a 20 s log of the single-rod two-chamber axis (scenarios/axes/single_rod_1khz.toml, the
// 3 mA multisine 1-30 Hz of docs/identification.md): (6) position only, (6) with the load
// pressure, and the two-chamber model with p_A, p_B.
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

// fit: 0 = (6) position only, 1 = (6) with the load pressure, 2 = two-chamber (p_A, p_B).
void BM_IdentifySingleRod20s(benchmark::State& state) {
  const ehs::scenario::Scenario s =
      ehs::scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/axes/single_rod_1khz.toml");
  ehs::identify::ExcitationSettings e;
  e.signal = ehs::identify::ExcitationSignal::Multisine;
  e.f_end_Hz = 30.0;
  e.duration_s = 20.0;
  e.log_pressure = state.range(0) == 1;
  e.log_chamber_pressures = state.range(0) == 2;
  const ehs::identify::ExcitationRun run = ehs::identify::run_excitation(s, e);
  ehs::identify::FitOptions o;
  o.max_relative_std_error = 10.0;  // as docs/identification.md's commands (a2 is weak at 3 mA)
  if (state.range(0) == 2) o.model = ehs::identify::FitModel::TwoChamber;
  std::size_t iterations = 0;
  for (auto _ : state) {
    const auto id = ehs::identify::identify_axis(run.log, s, o, "bench");
    iterations = id.fit.iterations;
    benchmark::DoNotOptimize(id.fit.groups.data());
  }
  state.counters["rows"] = static_cast<double>(run.log.size());
  state.counters["lm_iterations"] = static_cast<double>(iterations);
}

BENCHMARK(BM_IdentifySingleRod20s)
    ->ArgNames({"fit"})
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace
BENCHMARK_MAIN();

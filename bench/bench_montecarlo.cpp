// SPDX-License-Identifier: BSD-3-Clause
// ehs montecarlo's engine (studies::run_montecarlo): draws of 10 s of experiment_1khz over the default
// +-20 % box, no traces. Goal (docs/design-tools.md): 1000 draws on 2 threads in <= 6 s, parallel
// efficiency t(1 thread) / (2 t(2 threads)) >= 90 % (measured on 100 draws).
//   build/bin/bench_montecarlo                      # all three
//   build/bin/bench_montecarlo --benchmark_filter=/100/   # the efficiency pair only
#include <benchmark/benchmark.h>

#include <string>

#include "ehs/studies/montecarlo.hpp"

namespace {

void BM_MonteCarlo(benchmark::State& state) {
  const std::string file = std::string(EHS_SOURCE_DIR) + "/scenarios/paper/experiment_1khz.toml";
  ehs::studies::MonteCarloOptions o;
  o.runs = static_cast<std::size_t>(state.range(0));
  o.threads = static_cast<unsigned>(state.range(1));
  o.seed = 1;
  std::size_t diverged = 0;
  for (auto _ : state) {
    const auto r = ehs::studies::run_montecarlo(file, {{"sim.duration_s", "10"}}, o);
    diverged = 0;
    for (const auto& d : r.draws) diverged += d.outcome == ehs::studies::DrawOutcome::Diverged;
    benchmark::DoNotOptimize(r.draws.data());
  }
  state.counters["draws_per_s"] = benchmark::Counter(static_cast<double>(o.runs), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["diverged"] = static_cast<double>(diverged);
}

BENCHMARK(BM_MonteCarlo)
    ->ArgNames({"runs", "threads"})
    ->Args({100, 1})
    ->Args({100, 2})
    ->Args({1000, 2})
    ->Iterations(1)
    ->UseRealTime()
    ->Unit(benchmark::kSecond);

}  // namespace

BENCHMARK_MAIN();

// SPDX-License-Identifier: BSD-3-Clause
// One step of the real-time core: HgesoBacksteppingController::step (guard + discrete HGESO
// prediction/correction + half-sample lead + law (55) + saturation), in a loop whose measurement is
// a sine (a cheap plant stand-in that keeps the controller in its normal regime).
// Goals: <= 200 ns median, <= 2 us 99.9th percentile; with the setpoint shaper (BM_StepShaper*,
// a position-only streamed setpoint) <= 150 ns median.
//
//   build-rt/bin/bench_rt_step --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
//
// BM_Step is the usual Google Benchmark mean per step. BM_StepPercentiles times 1e6 individual
// steps with std::chrono::steady_clock (clock overhead subtracted, reported as clock_ns) and reports
// counters median_ns, p99_ns, p999_ns and max_ns. BM_CStep is BM_Step through the C ABI
// (ehs_rt_step: the input struct copied into AxisInput by the per-field plan made at create, the
// output copied back).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <vector>

#include "ehs/rt/ehs_rt.h"
#include "ehs/rt/hgeso_controller.hpp"

using namespace ehs;

namespace {

/// Stream::None: the built-in sine reference; otherwise the same sine streamed as a position
/// setpoint only, its derivatives made every step by the cubic fit (the default) or the shaper
/// w^4/(s+w)^4 at 100 rad/s.
enum class Stream { None, Shaper, Fit };
rt::HgesoControllerParams params_for(Stream s) {
  rt::HgesoControllerParams p;
  if (s == Stream::Shaper) p.reference.shaper_bandwidth_rad_s = 100.0;
  return p;
}
template <Stream stream>
struct Loop {
  rt::HgesoBacksteppingController ctl{params_for(stream)};
  rt::AxisOutput out;
  long k = 0;
  double step() noexcept {
    const double t = static_cast<double>(k++) * 1e-3;
    rt::AxisInput in{t, 0.02 * std::sin(3.14159 * t - 0.001), 0.0};
    if constexpr (stream != Stream::None) in.setpoint_m = 0.02 * std::sin(3.14159 * t);
    ctl.step(in, out);
    return out.current_mA;
  }
};

template <Stream stream>
void BM_Step(benchmark::State& state) {
  Loop<stream> loop;
  for (auto _ : state) benchmark::DoNotOptimize(loop.step());
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_Step<Stream::None>)->Name("BM_Step");
BENCHMARK(BM_Step<Stream::Shaper>)->Name("BM_StepShaper");
BENCHMARK(BM_Step<Stream::Fit>)->Name("BM_StepFit");

void BM_CStep(benchmark::State& state) {
  ehs_rt_params p;
  ehs_rt_default_params(&p);
  ehs_rt_controller* c = nullptr;
  char err[256];
  if (ehs_rt_create(&p, &c, err, sizeof err) != EHS_RT_OK) {
    state.SkipWithError(err);
    return;
  }
  ehs_rt_input in;
  ehs_rt_default_input(&in);
  ehs_rt_output out;
  out.struct_size = sizeof out;
  long k = 0;
  for (auto _ : state) {
    in.time_s = static_cast<double>(k++) * 1e-3;
    in.position_m = 0.02 * std::sin(3.14159 * in.time_s - 0.001);
    in.load_pressure_Pa = 0.0;
    benchmark::DoNotOptimize(ehs_rt_step(c, &in, &out));
    benchmark::DoNotOptimize(out.current_mA);
  }
  state.SetItemsProcessed(state.iterations());
  ehs_rt_destroy(c);
}
BENCHMARK(BM_CStep);

template <Stream streamed>
void BM_StepPercentiles(benchmark::State& state) {
  using clock = std::chrono::steady_clock;
  constexpr int n = 1000000;
  std::vector<double> ns(n);
  Loop<streamed> loop;
  for (auto _ : state) {
    // Clock overhead: the median of back-to-back readings.
    std::vector<double> overhead(10000);
    for (auto& o : overhead) {
      const auto a = clock::now();
      const auto b = clock::now();
      o = std::chrono::duration<double, std::nano>(b - a).count();
    }
    std::nth_element(overhead.begin(), overhead.begin() + 5000, overhead.end());
    const double clock_ns = overhead[5000];
    for (int i = 0; i < n; ++i) {
      const auto a = clock::now();
      benchmark::DoNotOptimize(loop.step());
      const auto b = clock::now();
      ns[static_cast<std::size_t>(i)] = std::chrono::duration<double, std::nano>(b - a).count() - clock_ns;
    }
    std::sort(ns.begin(), ns.end());
    auto pct = [&](double p) { return ns[static_cast<std::size_t>(p * (n - 1))]; };
    state.counters["median_ns"] = pct(0.5);
    state.counters["p99_ns"] = pct(0.99);
    state.counters["p999_ns"] = pct(0.999);
    state.counters["max_ns"] = ns.back();
    state.counters["clock_ns"] = clock_ns;
  }
}
BENCHMARK(BM_StepPercentiles<Stream::None>)->Name("BM_StepPercentiles")->Iterations(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepPercentiles<Stream::Shaper>)
    ->Name("BM_StepShaperPercentiles")
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_StepPercentiles<Stream::Fit>)->Name("BM_StepFitPercentiles")->Iterations(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();

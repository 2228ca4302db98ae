// SPDX-License-Identifier: BSD-3-Clause
// Sampled-data simulation speed: 10 s at 1 kHz, plant integrated with error control
// between samples. Goal: >= 1000x faster than real time, i.e. <= 10 ms wall per run.
//
//   build-sim/bin/bench_sampled_sim --benchmark_repetitions=15 --benchmark_report_aggregates_only=true
//
// Counters: rt_factor = simulated seconds per CPU second (Google Benchmark rates use CPU time);
// steps_per_sample = accepted integrator steps per 1 ms interval; rhs_per_sample =
// right-hand-side evaluations per interval; steady_peak_um = max |x1 - x1d| over t >= 5 s.
// Default integration settings (Fehlberg 7(8), tolerances 1e-6; see the accuracy test
// SampledLoop.DefaultIntegrationAgreesWithTightIntegration).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

#include "ehs/rt/reference.hpp"
#include "ehs/sim/sampled_loop.hpp"

// The proposed controller is benchmarked where the real-time core provides it.
#if __has_include("ehs/rt/hgeso_controller.hpp")
#include "ehs/rt/hgeso_controller.hpp"
#define EHS_BENCH_HAVE_HGESO 1
#endif

using namespace ehs;

namespace {

/// Proportional position control on the measurement, 0.02 sin(pi t) reference.
class PController final : public rt::AxisController {
 public:
  explicit PController(double Ts) : Ts_(Ts), ref_(rt::ReferenceParams{}) {}
  rt::Status step(const rt::AxisInput& in, rt::AxisOutput& out) noexcept override {
    const double r = ref_.at(in.time_s).r;
    out.current_mA = 5000.0 * (r - in.position_m);
    out.reference_m = r;
    out.status = rt::Status::Ok;
    return out.status;
  }
  void reset() noexcept override {}
  double sample_time_s() const noexcept override { return Ts_; }

 private:
  double Ts_;
  rt::Reference ref_;
};

/// The experiment-like plant: docs/paper-deviations.md item 5 uncertainty, paper friction, F_L = 1000 N, 12-bit ADC.
sim::SampledLoopSpec experiment_spec() {
  sim::SampledLoopSpec s;
  s.true_params = sim::paper_uncertainty_pattern().apply(s.nominal);
  s.load.value_N = 1000.0;
  s.duration_s = 10.0;
  s.position_sensor.adc_bits = 12;
  return s;
}

void run(benchmark::State& state, const sim::SampledLoopSpec& spec, rt::AxisController& c) {
  sim::RunResult last;
  for (auto _ : state) {
    sim::RunResult r = sim::simulate_sampled(spec, c);
    if (r.status != sim::RunStatus::Completed) {
      state.SkipWithError(r.message.c_str());
      return;
    }
    benchmark::DoNotOptimize(r.trace.data());
    last = std::move(r);
  }
  const sim::RunStats& stats = last.stats;
  double peak = 0.0;  // steady peak tracking error: max |x1 - x1d| over the second half
  for (const sim::TraceRow& row : last.trace) {
    if (row.t >= 0.5 * spec.duration_s) peak = std::max(peak, std::abs(row.x1 - row.x1d));
  }
  state.counters["steady_peak_um"] = peak * 1e6;
  const double samples = static_cast<double>(stats.samples - 1);
  state.counters["rt_factor"] =
      benchmark::Counter(spec.duration_s * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["steps_per_sample"] = static_cast<double>(stats.steps) / samples;
  state.counters["rejected_per_sample"] = static_cast<double>(stats.rejected_steps) / samples;
  state.counters["rhs_per_sample"] = static_cast<double>(stats.rhs_evaluations) / samples;
}

void BM_Sampled10s_P_Adc12(benchmark::State& state) {
  PController c(1e-3);
  run(state, experiment_spec(), c);
}
BENCHMARK(BM_Sampled10s_P_Adc12)->Unit(benchmark::kMillisecond);

void BM_Sampled10s_P_Adc12_Spool2(benchmark::State& state) {
  sim::SampledLoopSpec spec = experiment_spec();
  spec.spool.order = 2;
  spec.spool.bandwidth_Hz = 150.0;
  spec.spool.damping = 0.7;
  spec.position_sensor.noise_std_m = 5e-6;
  PController c(1e-3);
  run(state, spec, c);
}
BENCHMARK(BM_Sampled10s_P_Adc12_Spool2)->Unit(benchmark::kMillisecond);

#ifdef EHS_BENCH_HAVE_HGESO
// The proposed controller (discrete HGESO + (55), its defaults: omega_o = 2000 rad/s,
// rated current 50 mA) on the experiment-like plant with the 12-bit ADC.
void BM_Sampled10s_Hgeso_Adc12(benchmark::State& state) {
  rt::HgesoControllerParams p;
  p.axis.sample_time_s = 1e-3;
  rt::HgesoBacksteppingController c(p);
  run(state, experiment_spec(), c);
}
BENCHMARK(BM_Sampled10s_Hgeso_Adc12)->Unit(benchmark::kMillisecond);

// The same with the Dormand-Prince 5(4) pair between samples (sim.sampled_integrator = "dopri5"),
// and with the Fehlberg pair at tolerances 1e-8 (the accuracy reference for steady_peak_um).
void BM_Sampled10s_Hgeso_Adc12_Dopri5(benchmark::State& state) {
  rt::HgesoControllerParams p;
  rt::HgesoBacksteppingController c(p);
  sim::SampledLoopSpec spec = experiment_spec();
  spec.integration.method = sim::SampledIntegrator::Dopri5;
  run(state, spec, c);
}
BENCHMARK(BM_Sampled10s_Hgeso_Adc12_Dopri5)->Unit(benchmark::kMillisecond);

void BM_Sampled10s_Hgeso_Adc12_Tight(benchmark::State& state) {
  rt::HgesoControllerParams p;
  rt::HgesoBacksteppingController c(p);
  sim::SampledLoopSpec spec = experiment_spec();
  spec.integration.rel_tol = 1e-8;
  spec.integration.abs_tol = 1e-8;
  run(state, spec, c);
}
BENCHMARK(BM_Sampled10s_Hgeso_Adc12_Tight)->Unit(benchmark::kMillisecond);
#endif

}  // namespace

BENCHMARK_MAIN();

// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "ehs/analysis/comparison.hpp"

using namespace ehs;

namespace {

// A synthetic run: x1d = 0.02 sin(pi t), x1 = x1d delayed by `lag` plus a start-up error that
// vanishes by t = 1 s, u a square wave of +-amp toggling every `toggle` rows.
sim::RunResult synthetic_run(double lag, double amp, int toggle) {
  sim::RunResult run;
  const double Ts = 1e-3;
  for (int i = 0; i <= 4000; ++i) {
    sim::TraceRow r;
    r.t = i * Ts;
    r.x1d = 0.02 * std::sin(std::numbers::pi * r.t);
    r.x1 = 0.02 * std::sin(std::numbers::pi * (r.t - lag)) + (r.t < 1.0 ? 0.005 * (1.0 - r.t) : 0.0);
    r.u = ((i / toggle) % 2 == 0) ? amp : -amp;
    run.trace.push_back(r);
  }
  return run;
}

}  // namespace

TEST(Comparison, MetricsOfASyntheticRun) {
  const double lag = 0.0123;
  const auto run = synthetic_run(lag, 3.0, 10);
  const auto c = analysis::comparison_metrics(run);
  EXPECT_TRUE(c.completed);
  EXPECT_DOUBLE_EQ(c.duration_s, 4.0);
  // Steady part (t >= 2): pure delay, peak error 0.02 * 2 sin(pi lag / 2) <= 0.02 pi lag.
  const double steady_peak = 0.04 * std::sin(std::numbers::pi * lag / 2.0);
  EXPECT_NEAR(c.steady_peak_error_m, steady_peak, 1e-6);
  EXPECT_NEAR(c.peak_error_m, 0.005 - 0.02 * std::sin(std::numbers::pi * lag), 1e-9);  // t = 0
  EXPECT_GT(c.rms_error_m, c.steady_rms_error_m);
  EXPECT_NEAR(c.phase_lag_s, lag, 1e-4);
  EXPECT_DOUBLE_EQ(c.peak_current_mA, 3.0);
  // 4001 rows toggling every 10: 400 jumps of 6 mA; 200 of them in the steady half.
  EXPECT_NEAR(c.current_total_variation_mA, 400 * 6.0, 1e-9);
  EXPECT_NEAR(c.steady_current_total_variation_mA, 200 * 6.0, 6.0 + 1e-9);
}

TEST(Comparison, RatioAndIncompleteRuns) {
  auto a = analysis::comparison_metrics(synthetic_run(0.01, 1.0, 5));
  auto b = analysis::comparison_metrics(synthetic_run(0.03, 1.0, 5));
  EXPECT_NEAR(analysis::peak_error_ratio(a, b), a.peak_error_m / b.peak_error_m, 1e-15);
  analysis::ComparisonMetrics zero;
  EXPECT_TRUE(std::isnan(analysis::peak_error_ratio(a, zero)));

  sim::RunResult diverged;
  diverged.status = sim::RunStatus::Diverged;
  diverged.message = "diverged at t = 0.1 s";
  const auto d = analysis::comparison_metrics(diverged);
  EXPECT_FALSE(d.completed);
  EXPECT_EQ(d.message, "diverged at t = 0.1 s");
  EXPECT_TRUE(std::isnan(d.phase_lag_s));
  EXPECT_EQ(d.peak_error_m, 0.0);
}

// ---------------------------------------------------------------------------------------------
// The emulated experiment of Table II: Ts = 1 ms, 12-bit position ADC on
// +-0.043 m, the docs/paper-deviations.md item 5 uncertainty pattern on the simulated plant, F_L = 1000 N, a noisy
// pressure sensor (0.1 MPa std, 12-bit over +-P_s), 50 mA rated current, x1d = 0.02 sin(pi t).
// The numbers are printed (docs/baselines.md quotes them); the assertions are what the
// comparison shows, with margins.

#include <cstdio>

#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"
#include "ehs/sim/sampled_loop.hpp"

namespace {

sim::SampledLoopSpec emulated_experiment(bool ideal_sensors = false) {
  sim::SampledLoopSpec s;
  s.true_params = sim::paper_uncertainty_pattern().apply(s.nominal);
  s.load.value_N = 1000.0;
  s.duration_s = 6.0;
  s.seed = 7;
  if (!ideal_sensors) {
    s.position_sensor.adc_bits = 12;
    s.position_sensor.adc_min_m = -0.043;
    s.position_sensor.adc_max_m = 0.043;
    s.pressure_sensor.noise_std_Pa = 1.0e5;
    s.pressure_sensor.adc_bits = 12;
  }
  s.valve_drive.rated_current_mA = 50.0;
  return s;
}

rt::ReferenceParams paper_reference() {
  rt::ReferenceParams r;
  r.amplitude_m = 0.02;
  r.frequency_Hz = 0.5;
  return r;
}

analysis::ComparisonMetrics run_and_print(const char* name, const sim::SampledLoopSpec& spec,
                                          rt::AxisController& c) {
  const auto m = analysis::comparison_metrics(sim::simulate_sampled(spec, c));
  std::printf("  %-34s peak %7.3f mm  steady peak %7.3f mm  steady rms %7.3f mm  lag %7.4f s  "
              "peak current %6.2f mA  steady TV %9.0f mA%s\n",
              name, m.peak_error_m * 1e3, m.steady_peak_error_m * 1e3, m.steady_rms_error_m * 1e3,
              m.phase_lag_s, m.peak_current_mA, m.steady_current_total_variation_mA,
              m.completed ? "" : "  (did not complete)");
  return m;
}

}  // namespace

TEST(TableTwo, EmulatedExperimentProposedVersusBaselines) {
  const auto spec = emulated_experiment();
  std::printf("emulated experiment (Ts = 1 ms, 12-bit ADC, docs/paper-deviations.md item 5, F_L = 1000 N, 6 s; "
              "steady = t >= 3 s):\n");
  rt::HgesoControllerParams hp;
  hp.reference = paper_reference();
  rt::HgesoBacksteppingController proposed(hp);
  const auto P = run_and_print("proposed (55) + discrete HGESO", spec, proposed);

  rt::ConventionalBacksteppingParams bp;
  bp.reference = paper_reference();
  rt::ConventionalBackstepping printed_sensor(bp);
  const auto Bs = run_and_print("(72) printed gains, p sensor", spec, printed_sensor);
  bp.pressure_source = rt::PressureSource::Observer;
  rt::ConventionalBackstepping printed_observer(bp);
  const auto Bo = run_and_print("(72) printed gains, p from HGESO", spec, printed_observer);
  bp.pressure_source = rt::PressureSource::Sensor;
  rt::ConventionalBackstepping variant(rt::sampled_1khz_variant(bp));
  const auto Bv = run_and_print("(72) 1 kHz variant, p sensor", spec, variant);
  rt::ConventionalBackstepping tuned(rt::tuned_1khz_variant(bp));
  const auto Bt = run_and_print("(72) tuned 1 kHz (k0b 1e5), p sensor", spec, tuned);
  // The same with the pressure from the HGESO: the observer's lag needs lower k1b, k2b.
  rt::ConventionalBacksteppingParams op = rt::tuned_1khz_variant(bp);
  op.pressure_source = rt::PressureSource::Observer;
  op.observer.bandwidth_rad_s = 1000.0;
  op.gains.k1b = 400.0;
  op.gains.k2b = 700.0;
  rt::ConventionalBackstepping tuned_obs(op);
  const auto Bto = run_and_print("(72) tuned, p from HGESO", spec, tuned_obs);

  rt::PidControllerParams pp;
  pp.reference = paper_reference();
  rt::PidController pid(pp);
  const auto Pid = run_and_print("PID (defaults)", spec, pid);
  rt::LadrcControllerParams lp;
  lp.reference = paper_reference();
  rt::LadrcController ladrc(lp);
  const auto L = run_and_print("LADRC order 1 (defaults)", spec, ladrc);

  std::printf("  peak-error ratio proposed / (72) printed (sensor): %.3f (steady peak: %.3f)\n",
              analysis::peak_error_ratio(P, Bs), P.steady_peak_error_m / Bs.steady_peak_error_m);
  std::printf("  peak-error ratio proposed / (72) 1 kHz variant:    %.3f (steady peak: %.3f)\n",
              analysis::peak_error_ratio(P, Bv), P.steady_peak_error_m / Bv.steady_peak_error_m);
  std::printf("  peak-error ratio proposed / (72) tuned 1 kHz:      %.3f (steady peak: %.3f)\n",
              analysis::peak_error_ratio(P, Bt), P.steady_peak_error_m / Bt.steady_peak_error_m);
  std::printf("  paper, Table II: 0.39 mm / 1.11 mm = 0.35; lag 0.13 s / 0.17 s\n");

  for (const auto* m : {&P, &Bs, &Bo, &Bv, &Bt, &Bto, &Pid, &L}) EXPECT_TRUE(m->completed) << m->message;
  // The proposed method beats every form of the baseline (72) in steady peak error.
  EXPECT_LT(P.steady_peak_error_m, 0.5 * Bs.steady_peak_error_m);
  EXPECT_LT(P.steady_peak_error_m, 0.5 * Bv.steady_peak_error_m);
  EXPECT_LT(P.steady_peak_error_m, 0.1 * Bo.steady_peak_error_m);
  // The printed gains chatter at 1 kHz: the current hits the rated limit and its total variation
  // is orders of magnitude above the proposed method's; the variant does not.
  EXPECT_DOUBLE_EQ(Bs.peak_current_mA, 50.0);
  EXPECT_GT(Bs.steady_current_total_variation_mA, 50.0 * P.steady_current_total_variation_mA);
  EXPECT_LT(Bv.peak_current_mA, 30.0);
  EXPECT_LT(Bv.steady_current_total_variation_mA, 3.0 * P.steady_current_total_variation_mA);
  // Given a working integral, the baseline comes within a factor of a few of the proposed method
  // (which still wins), with either pressure source.
  EXPECT_LT(Bt.steady_peak_error_m, 0.2 * Bv.steady_peak_error_m);
  EXPECT_LT(P.steady_peak_error_m, Bt.steady_peak_error_m);
  EXPECT_LT(Bto.steady_peak_error_m, 1e-4);
  EXPECT_LT(Bt.steady_current_total_variation_mA, 3.0 * P.steady_current_total_variation_mA);
  // PID and LADRC run and stay well inside the stroke.
  EXPECT_LT(Pid.steady_peak_error_m, 2e-3);
  EXPECT_LT(L.steady_peak_error_m, 1e-4);
}

// Why the printed gains chatter: the sample time, not the 12-bit ADC or the pressure noise.
// With ideal sensors they still chatter at 1 ms; at 0.5 ms (k2b Ts = 3) the same controller is
// smooth and accurate.
TEST(TableTwo, PrintedBaselineChattersBecauseOfTheSampleTime) {
  const auto ideal = emulated_experiment(true);
  std::printf("(72) printed gains, pressure sensor, ideal sensors:\n");
  rt::ConventionalBacksteppingParams bp;
  bp.reference = paper_reference();
  rt::ConventionalBackstepping at1ms(bp);
  const auto A = run_and_print("Ts = 1 ms", ideal, at1ms);
  bp.axis.sample_time_s = 0.5e-3;
  rt::ConventionalBackstepping at05ms(bp);
  const auto B = run_and_print("Ts = 0.5 ms", ideal, at05ms);
  EXPECT_DOUBLE_EQ(A.peak_current_mA, 50.0);
  EXPECT_GT(A.steady_current_total_variation_mA, 1e5);
  EXPECT_LT(B.steady_current_total_variation_mA, 200.0);
  EXPECT_LT(B.steady_peak_error_m, 0.5 * A.steady_peak_error_m);
}

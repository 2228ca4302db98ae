// SPDX-License-Identifier: BSD-3-Clause
// Sampled-data loop: ZOH integration against closed forms and tighter integrations, the sensor
// and actuator models in the loop, noise determinism, spool dynamics, delay, stops, validation.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <unsupported/Eigen/MatrixFunctions>
#include <vector>

#include "ehs/rt/reference.hpp"
#include "../../src/sim/ode.hpp"
#include "ehs/sim/sampled_loop.hpp"

using namespace ehs;
using namespace ehs::sim;

namespace {

/// P(D) control of position on the measured y, with the paper's slow sine as reference. Enough to
/// close the loop stably (loop bandwidth about kp * 0.01 rad/s).
class PdController final : public rt::AxisController {
 public:
  PdController(double Ts, double kp_mA_per_m, double kd_mAs_per_m = 0.0, rt::ReferenceParams ref = {})
      : Ts_(Ts), kp_(kp_mA_per_m), kd_(kd_mAs_per_m), ref_(ref) {}
  rt::Status step(const rt::AxisInput& in, rt::AxisOutput& out) noexcept override {
    const double r = ref_.at(in.time_s).r;
    const double e = r - in.position_m;
    const double de = first_ ? 0.0 : (e - e_prev_) / Ts_;
    first_ = false;
    e_prev_ = e;
    out.current_mA = kp_ * e + kd_ * de;
    out.reference_m = r;
    out.z_hat[0] = in.position_m;
    out.status = rt::Status::Ok;
    return out.status;
  }
  void reset() noexcept override {
    first_ = true;
    e_prev_ = 0.0;
    ++resets;
  }
  double sample_time_s() const noexcept override { return Ts_; }
  int resets = 0;

 private:
  double Ts_, kp_, kd_;
  rt::Reference ref_;
  bool first_ = true;
  double e_prev_ = 0.0;
};

/// Outputs command(k) at sample k whatever it measures; records what it was given.
class ScriptedController final : public rt::AxisController {
 public:
  ScriptedController(double Ts, std::function<double(std::size_t)> command,
                     std::function<rt::Status(std::size_t)> status = nullptr)
      : Ts_(Ts), command_(std::move(command)), status_(std::move(status)) {}
  rt::Status step(const rt::AxisInput& in, rt::AxisOutput& out) noexcept override {
    inputs.push_back(in);
    out.current_mA = command_(k_);
    out.status = status_ ? status_(k_) : rt::Status::Ok;
    ++k_;
    return out.status;
  }
  void reset() noexcept override {
    k_ = 0;
    inputs.clear();
  }
  double sample_time_s() const noexcept override { return Ts_; }
  std::vector<rt::AxisInput> inputs;

 private:
  double Ts_;
  std::function<double(std::size_t)> command_;
  std::function<rt::Status(std::size_t)> status_;
  std::size_t k_ = 0;
};

FrictionParams no_friction() {
  FrictionParams f;
  f.fv_Ns_per_m = f.fc_N = f.fs_N = 0.0;
  return f;
}

/// docs/paper-deviations.md item 5: the true plant of the paper scenarios.
model::PlantParams notes_item5_plant() { return paper_uncertainty_pattern().apply(model::PlantParams{}); }

/// The experiment-like plant: docs/paper-deviations.md item 5 uncertainty, paper friction, F_L = 1000 N.
SampledLoopSpec experiment_spec(double duration_s) {
  SampledLoopSpec s;
  s.true_params = notes_item5_plant();
  s.duration_s = duration_s;
  return s;
}

rt::ReferenceParams slow_sine() {
  rt::ReferenceParams r;
  r.amplitude_m = 0.02;
  r.frequency_Hz = 0.5;
  return r;
}

double max_abs_diff(const std::vector<TraceRow>& a, const std::vector<TraceRow>& b, double TraceRow::*f) {
  double m = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i].*f - b[i].*f));
  return m;
}

/// The same ZOH loop computed a different way: one ehs::sim::integrate_dense (Dormand-Prince,
/// dense output) call per sample interval, with tight tolerances. Ideal ADC, DAC and spool; the
/// position noise is drawn from the same stream as the simulator's.
std::vector<PlantState> piecewise_reference(const SampledLoopSpec& spec, rt::AxisController& c, double tol) {
  const TruePlant plant(spec.true_params, spec.friction, spec.load);
  GaussianNoise noise(stream_seed(spec.seed, 0));
  const double Ts = c.sample_time_s();
  const auto n = static_cast<std::size_t>(std::floor(spec.duration_s / Ts + 1e-9));
  c.reset();
  std::vector<PlantState> xs;
  PlantState x = spec.x0;
  for (std::size_t k = 0; k <= n; ++k) {
    const double t0 = static_cast<double>(k) * Ts;
    xs.push_back(x);
    const double n = spec.position_sensor.noise_std_m > 0.0 ? noise.next() : 0.0;
    rt::AxisInput in{t0, x[0] + spec.position_sensor.noise_std_m * n, x[2]};
    rt::AxisOutput out;
    (void)c.step(in, out);
    const double u = out.current_mA;
    if (k == n) break;
    // Scaled as the simulator scales, so that one tolerance covers metres and pascals.
    const std::array<double, 3> sc{0.02, 0.1, 1e6};
    std::array<double, 3> q{x[0] / sc[0], x[1] / sc[1], x[2] / sc[2]};
    auto rhs = [&](const std::array<double, 3>& qq, std::array<double, 3>& dq, double t) {
      const PlantState dx = plant.derivative({qq[0] * sc[0], qq[1] * sc[1], qq[2] * sc[2]}, u, t0 + t);
      for (int i = 0; i < 3; ++i) dq[i] = dx[i] / sc[i];
    };
    std::array<double, 3> q_end = q;
    integrate_dense<3>(rhs, q, Ts, Ts, OdeTolerances{tol, tol, 1e-7},
                       [&](double t, const std::array<double, 3>& qs) {
                         if (t > 0.0) q_end = qs;
                       },
                       [](double, const std::array<double, 3>&) { return false; });
    x = {q_end[0] * sc[0], q_end[1] * sc[1], q_end[2] * sc[2]};
  }
  return xs;
}

}  // namespace

// Open loop with u = 0 and friction off: (5)-(6) are linear, dx/dt = A x + g with constant load;
// the exact solution is the matrix exponential of the augmented system.
// At the default tolerances the error stays within the stated claim (1 nm, 1 um/s, 20 Pa) even
// with a 1 MPa hydraulic oscillation ringing down; at 1e-11 it is orders of magnitude smaller.
TEST(SampledLoop, OpenLoopZeroCurrentMatchesMatrixExponential) {
  SampledLoopSpec spec;
  spec.friction = no_friction();
  spec.load.value_N = 1000.0;
  spec.x0 = {0.01, 0.05, 2.0e6};
  spec.duration_s = 0.2;
  ScriptedController c(1e-3, [](std::size_t) { return 0.0; });

  const model::Coefficients k = model::derive_coefficients(spec.true_params);
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  M(0, 1) = 1.0;
  M(1, 0) = -k.a1;
  M(1, 1) = -k.a2;
  M(1, 2) = k.a3;
  M(1, 3) = -k.inv_m * spec.load.value_N;
  M(2, 1) = -k.h2;
  M(2, 2) = -k.h3;
  // exp(M t) on the scaled state (x / scale), which keeps the matrix well conditioned.
  const Eigen::Vector4d sc(0.02, 0.1, 1e6, 1.0);
  const Eigen::Matrix4d Ms = sc.cwiseInverse().asDiagonal() * M * sc.asDiagonal();
  const Eigen::Vector4d q0(spec.x0[0] / sc[0], spec.x0[1] / sc[1], spec.x0[2] / sc[2], 1.0);

  auto errors = [&](double tol) {
    SampledLoopSpec s = spec;
    s.integration.rel_tol = s.integration.abs_tol = tol;
    const RunResult r = simulate_sampled(s, c);
    EXPECT_EQ(r.status, RunStatus::Completed) << r.message;
    EXPECT_EQ(r.trace.size(), 201u);
    std::array<double, 3> e{0, 0, 0};
    for (const TraceRow& row : r.trace) {
      const Eigen::Vector4d xe = sc.asDiagonal() * ((Ms * row.t).exp() * q0);
      e[0] = std::max(e[0], std::abs(row.x1 - xe[0]));
      e[1] = std::max(e[1], std::abs(row.x2 - xe[1]));
      e[2] = std::max(e[2], std::abs(row.x3 - xe[2]));
      EXPECT_EQ(row.u, 0.0);
    }
    EXPECT_NEAR(r.trace[100].t, 0.1, 1e-15);
    return e;
  };
  const auto e_default = errors(SampledIntegration{}.rel_tol);
  EXPECT_LT(e_default[0], 1e-9) << "x1 [m]";
  EXPECT_LT(e_default[1], 1e-6) << "x2 [m/s]";
  EXPECT_LT(e_default[2], 20.0) << "x3 [Pa]";
  const auto e_tight = errors(1e-11);
  EXPECT_LT(e_tight[0], 1e-12) << "x1 [m]";
  EXPECT_LT(e_tight[1], 1e-9) << "x2 [m/s]";
  EXPECT_LT(e_tight[2], 0.05) << "x3 [Pa]";
}

// The accuracy claim of the default integration settings (Fehlberg 7(8), tolerances 1e-6): on
// the experiment-like plant (docs/paper-deviations.md item 5, paper friction, F_L = 1000 N) under a closed sampled
// loop whose command jumps every sample (PD on a noisy measurement), the trace agrees with
// (a) the simulator's Dormand-Prince 5(4) at tolerances 1e-12 and (b) an independent piecewise
// integrate_dense at 1e-12, to 1 nm in x1, 1 um/s in x2 and 20 Pa in x3 (the experiment's ADC
// LSB is 21 um).
TEST(SampledLoop, DefaultIntegrationAgreesWithTightIntegration) {
  SampledLoopSpec spec = experiment_spec(1.0);
  spec.pressure_sensor.enabled = false;
  spec.position_sensor.noise_std_m = 5e-6;
  PdController c(1e-3, 5000.0, 5.0, slow_sine());
  const RunResult run = simulate_sampled(spec, c);
  ASSERT_EQ(run.status, RunStatus::Completed) << run.message;
  ASSERT_EQ(SampledIntegration{}.method, SampledIntegrator::Fehlberg78);

  SampledLoopSpec tight = spec;
  tight.integration.rel_tol = tight.integration.abs_tol = 1e-12;
  tight.integration.method = SampledIntegrator::Dopri5;
  const RunResult ref = simulate_sampled(tight, c);
  ASSERT_EQ(ref.trace.size(), run.trace.size());
  EXPECT_LT(max_abs_diff(run.trace, ref.trace, &TraceRow::x1), 1e-9);
  EXPECT_LT(max_abs_diff(run.trace, ref.trace, &TraceRow::x2), 1e-6);
  EXPECT_LT(max_abs_diff(run.trace, ref.trace, &TraceRow::x3), 20.0);
  EXPECT_LT(max_abs_diff(run.trace, ref.trace, &TraceRow::u), 1e-4);
  EXPECT_GT(max_abs_diff(run.trace, std::vector<TraceRow>(run.trace.size()), &TraceRow::u), 1.0);

  const auto xs = piecewise_reference(spec, c, 1e-12);
  ASSERT_EQ(xs.size(), run.trace.size());
  double e1 = 0, e2 = 0, e3 = 0, t1 = 0, t3 = 0;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    e1 = std::max(e1, std::abs(run.trace[i].x1 - xs[i][0]));
    e2 = std::max(e2, std::abs(run.trace[i].x2 - xs[i][1]));
    e3 = std::max(e3, std::abs(run.trace[i].x3 - xs[i][2]));
    t1 = std::max(t1, std::abs(ref.trace[i].x1 - xs[i][0]));
    t3 = std::max(t3, std::abs(ref.trace[i].x3 - xs[i][2]));
  }
  EXPECT_LT(e1, 1e-9);
  EXPECT_LT(e2, 1e-6);
  EXPECT_LT(e3, 20.0);
  EXPECT_LT(t1, 1e-11);  // the two tight solutions agree far below the claim
  EXPECT_LT(t3, 0.1);
  // The loop does track: the run is a meaningful case, not a plant at rest.
  EXPECT_GT(std::abs(run.trace[250].x1), 0.01);
  // Dormand-Prince at the default tolerances meets the same claim.
  SampledLoopSpec dp = spec;
  dp.integration.method = SampledIntegrator::Dopri5;
  const RunResult run_dp = simulate_sampled(dp, c);
  EXPECT_LT(max_abs_diff(run_dp.trace, ref.trace, &TraceRow::x1), 1e-9);
  EXPECT_LT(max_abs_diff(run_dp.trace, ref.trace, &TraceRow::x3), 20.0);
}

// Same claim with a second-order spool integrated with the plant.
TEST(SampledLoop, DefaultIntegrationAgreesWithTightIntegrationWithSpool) {
  SampledLoopSpec spec = experiment_spec(0.5);
  spec.spool.order = 2;
  spec.spool.bandwidth_Hz = 150.0;
  spec.spool.damping = 0.7;
  PdController c(1e-3, 5000.0, 0.0, slow_sine());
  const RunResult run = simulate_sampled(spec, c);
  SampledLoopSpec tight = spec;
  tight.integration.rel_tol = tight.integration.abs_tol = 1e-12;
  tight.integration.method = SampledIntegrator::Dopri5;
  const RunResult ref = simulate_sampled(tight, c);
  ASSERT_EQ(run.status, RunStatus::Completed) << run.message;
  EXPECT_LT(max_abs_diff(run.trace, ref.trace, &TraceRow::x1), 1e-9);
  EXPECT_LT(max_abs_diff(run.trace, ref.trace, &TraceRow::x3), 20.0);
}

TEST(SampledLoop, OneRowPerSampleWithControllerOutputsAndReset) {
  SampledLoopSpec spec = experiment_spec(0.1);
  PdController c(1e-3, 5000.0, 0.0, slow_sine());
  (void)simulate_sampled(spec, c);
  const RunResult r = simulate_sampled(spec, c);
  EXPECT_EQ(c.resets, 2);
  ASSERT_EQ(r.trace.size(), 101u);
  EXPECT_EQ(r.stats.samples, 101u);
  EXPECT_GT(r.stats.steps, 0u);
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    const TraceRow& row = r.trace[k];
    EXPECT_DOUBLE_EQ(row.t, static_cast<double>(k) * 1e-3);
    EXPECT_EQ(row.y, row.x1);  // ideal sensor
    EXPECT_EQ(row.z1_hat, row.y);
    EXPECT_EQ(row.x1d, rt::Reference(slow_sine()).at(row.t).r);
    EXPECT_EQ(row.z1, row.x1);
    EXPECT_EQ(row.z2, row.x2);
  }
}

// True z4 with an ideal spool equals TruePlant::normal_form; with a spool, z4 is relative to the
// coil current u (the row's u), so z4 differs by beta (i - u) at the same state.
TEST(SampledLoop, TrueNormalFormIsRelativeToTheCoilCurrent) {
  SampledLoopSpec spec = experiment_spec(0.05);
  spec.spool.order = 1;
  spec.spool.bandwidth_Hz = 100.0;
  ScriptedController c(1e-3, [](std::size_t) { return 5.0; });
  const RunResult r = simulate_sampled(spec, c);
  ASSERT_EQ(r.status, RunStatus::Completed) << r.message;
  const TruePlant plant(spec.true_params, spec.friction, spec.load);
  const model::Coefficients n = model::derive_coefficients(spec.nominal);
  // At t = 0 the spool is at rest (i = 0), so d(u) = d(0) - beta u.
  const TraceRow& row = r.trace[0];
  const auto z0 = plant.normal_form({row.x1, row.x2, row.x3}, 0.0, 0.0, n);
  EXPECT_NEAR(row.z4, z0[3] - model::beta(n, z0[0], z0[1], z0[2], 1.0) * 5.0, 1e-6 * std::abs(row.z4));
}

TEST(SampledLoop, PositionAdcInTheLoop) {
  SampledLoopSpec spec = experiment_spec(0.5);
  spec.position_sensor.adc_bits = 12;
  PdController c(1e-3, 5000.0, 0.0, slow_sine());
  const RunResult r = simulate_sampled(spec, c);
  ASSERT_EQ(r.status, RunStatus::Completed) << r.message;
  const double q = 0.086 / 4096.0;
  double worst = 0.0;
  for (const TraceRow& row : r.trace) {
    const double code = (row.y + 0.043) / q;
    EXPECT_NEAR(code, std::round(code), 1e-9);
    EXPECT_EQ(row.y, quantize(row.x1, -0.043, 0.043, 12));
    worst = std::max(worst, std::abs(row.y - row.x1));
  }
  EXPECT_LE(worst, q / 2 * (1 + 1e-12));
  EXPECT_GT(worst, q / 4);  // the quantisation is visible
}

TEST(SampledLoop, PressureSensorInTheLoop) {
  SampledLoopSpec spec = experiment_spec(0.05);
  spec.pressure_sensor.adc_bits = 10;
  ScriptedController c(1e-3, [](std::size_t) { return 1.0; });
  const RunResult r = simulate_sampled(spec, c);
  ASSERT_EQ(c.inputs.size(), r.trace.size());
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    EXPECT_EQ(c.inputs[k].load_pressure_Pa, quantize(r.trace[k].x3, -12e6, 12e6, 10));
  }
  spec.pressure_sensor.enabled = false;
  (void)simulate_sampled(spec, c);
  for (const auto& in : c.inputs) EXPECT_TRUE(std::isnan(in.load_pressure_Pa));
}

// Same seed: identical run, bit for bit. Different seed: different noise.
TEST(SampledLoop, NoiseIsDeterministicPerSeed) {
  SampledLoopSpec spec = experiment_spec(0.3);
  spec.position_sensor.noise_std_m = 5e-6;
  spec.position_sensor.adc_bits = 12;
  spec.pressure_sensor.noise_std_Pa = 1e4;
  spec.seed = 42;
  PdController c(1e-3, 5000.0, 0.0, slow_sine());
  const RunResult a = simulate_sampled(spec, c);
  const RunResult b = simulate_sampled(spec, c);
  ASSERT_EQ(a.trace.size(), b.trace.size());
  EXPECT_EQ(std::memcmp(a.trace.data(), b.trace.data(), a.trace.size() * sizeof(TraceRow)), 0);
  spec.seed = 43;
  const RunResult d = simulate_sampled(spec, c);
  EXPECT_GT(max_abs_diff(a.trace, d.trace, &TraceRow::y), 0.0);
}

// With the plant at rest (no load, no friction, u = 0, x = 0) the measurements are the noise:
// its sample mean and standard deviation over 20001 samples lie within 5 sigma of their
// sampling distributions (the seed is fixed, so this is deterministic).
TEST(SampledLoop, NoiseHasTheRequestedStandardDeviation) {
  SampledLoopSpec spec;
  spec.friction = no_friction();
  spec.load.value_N = 0.0;
  spec.duration_s = 20.0;
  spec.position_sensor.noise_std_m = 1e-5;
  spec.pressure_sensor.noise_std_Pa = 5e4;
  spec.seed = 7;
  ScriptedController c(1e-3, [](std::size_t) { return 0.0; });
  const RunResult r = simulate_sampled(spec, c);
  ASSERT_EQ(c.inputs.size(), 20001u);
  auto check = [](const std::vector<double>& v, double sigma) {
    const double n = static_cast<double>(v.size());
    double mean = 0.0;
    for (double x : v) mean += x;
    mean /= n;
    double var = 0.0;
    for (double x : v) var += (x - mean) * (x - mean);
    const double sd = std::sqrt(var / (n - 1.0));
    EXPECT_LT(std::abs(mean), 5.0 * sigma / std::sqrt(n));
    EXPECT_LT(std::abs(sd / sigma - 1.0), 5.0 / std::sqrt(2.0 * n));
  };
  std::vector<double> y, p;
  for (const auto& in : c.inputs) {
    y.push_back(in.position_m);
    p.push_back(in.load_pressure_Pa);
  }
  check(y, 1e-5);
  check(p, 5e4);
  // The plant itself stayed at rest: the noise is in the measurement only.
  EXPECT_EQ(r.trace.back().x1, 0.0);
  // Position and pressure noise are different streams.
  EXPECT_NE(y[1] / 1e-5, p[1] / 5e4);
}

// DAC quantisation and saturation act on the command; the trace records the applied current.
TEST(SampledLoop, DacAndSaturationShapeTheAppliedCurrent) {
  SampledLoopSpec spec = experiment_spec(0.02);
  spec.valve_drive.dac_bits = 8;
  spec.valve_drive.dac_range_mA = 50.0;
  spec.valve_drive.rated_current_mA = 30.0;
  const double cmds[] = {10.0, 60.0, -60.0, 29.9, -0.1, 0.2};
  const double applied[] = {10.15625, 30.0, -30.0, 30.0, 0.0, 0.390625};  // hand-computed, q = 0.390625 mA
  ScriptedController c(1e-3, [&](std::size_t k) { return cmds[k % 6]; });
  const RunResult r = simulate_sampled(spec, c);
  ASSERT_EQ(r.status, RunStatus::Completed) << r.message;
  for (std::size_t k = 0; k < r.trace.size(); ++k) EXPECT_EQ(r.trace[k].u, applied[k % 6]) << k;
  // 60, -60 and 29.9 saturate: 3 of every 6 samples; 21 samples -> k = 0..20.
  EXPECT_EQ(r.stats.saturated_samples, 3u * 3u + 2u);
}

// With the delay option the command computed at sample k is applied on [t_k+1, t_k+2).
TEST(SampledLoop, ComputationDelayShiftsTheCommandByOneSample) {
  SampledLoopSpec spec = experiment_spec(0.05);
  ScriptedController c(1e-3, [](std::size_t k) { return 0.1 * static_cast<double>(k); });
  const RunResult now = simulate_sampled(spec, c);
  spec.computation_delay = true;
  const RunResult late = simulate_sampled(spec, c);
  ASSERT_EQ(now.trace.size(), late.trace.size());
  EXPECT_EQ(late.trace[0].u, 0.0);
  for (std::size_t k = 0; k + 1 < now.trace.size(); ++k) {
    EXPECT_EQ(now.trace[k].u, 0.1 * static_cast<double>(k));
    EXPECT_EQ(late.trace[k + 1].u, now.trace[k].u);
  }
  // The plant sees it: the delayed run lags.
  EXPECT_LT(late.trace.back().x1, now.trace.back().x1);
}

TEST(SampledLoop, ClosedLoopWithDelayStillTracks) {
  SampledLoopSpec spec = experiment_spec(2.0);
  spec.computation_delay = true;
  PdController c(1e-3, 5000.0, 0.0, slow_sine());
  const RunResult r = simulate_sampled(spec, c);
  ASSERT_EQ(r.status, RunStatus::Completed) << r.message;
  double peak = 0.0;
  for (const TraceRow& row : r.trace) {
    if (row.t >= 1.0) peak = std::max(peak, std::abs(row.x1 - row.x1d));
  }
  EXPECT_LT(peak, 3e-3);
}

// A first-order spool's output follows 1 - exp(-t/tau) under a held step.
TEST(SampledPlant, FirstOrderSpoolStepResponse) {
  SampledLoopSpec spec;
  spec.spool.order = 1;
  spec.spool.bandwidth_Hz = 80.0;
  SampledPlant p(spec);
  const double tau = 1.0 / (2.0 * std::numbers::pi * 80.0);
  for (int k = 1; k <= 20; ++k) {
    const double t = k * 1e-3;
    ASSERT_TRUE(p.advance(8.0, t)) << p.stop_reason();
    EXPECT_NEAR(p.valve_current_mA(8.0), 8.0 * (1.0 - std::exp(-t / tau)), 1e-6) << t;
  }
  EXPECT_EQ(p.spool_state()[1], 0.0);
}

// A second-order spool's output follows the underdamped closed-form step response.
TEST(SampledPlant, SecondOrderSpoolStepResponse) {
  SampledLoopSpec spec;
  spec.spool.order = 2;
  spec.spool.bandwidth_Hz = 120.0;
  spec.spool.damping = 0.4;
  SampledPlant p(spec);
  const double w = 2.0 * std::numbers::pi * 120.0, z = 0.4, wd = w * std::sqrt(1.0 - z * z);
  for (int k = 1; k <= 30; ++k) {
    const double t = k * 1e-3;
    ASSERT_TRUE(p.advance(-6.0, t)) << p.stop_reason();
    const double s = 1.0 - std::exp(-z * w * t) * (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t));
    EXPECT_NEAR(p.valve_current_mA(-6.0), -6.0 * s, 1e-6) << t;
  }
}

TEST(SampledPlant, IdealSpoolPassesTheCurrent) {
  SampledPlant p(SampledLoopSpec{});
  EXPECT_EQ(p.valve_current_mA(3.5), 3.5);
  EXPECT_EQ(p.spool_state()[0], 0.0);
}

TEST(SampledLoop, LeavingTheStrokeStopsTheRunWithTimeAndState) {
  SampledLoopSpec spec = experiment_spec(2.0);
  ScriptedController c(1e-3, [](std::size_t) { return 20.0; });
  const RunResult r = simulate_sampled(spec, c);
  EXPECT_EQ(r.status, RunStatus::Diverged);
  EXPECT_NE(r.message.find("piston left the stroke"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("t = "), std::string::npos);
  EXPECT_NE(r.message.find("x1 = "), std::string::npos);
  EXPECT_LT(r.trace.size(), 2001u);
}

TEST(SampledLoop, NonFiniteCommandStopsTheRun) {
  SampledLoopSpec spec = experiment_spec(0.1);
  ScriptedController c(1e-3, [](std::size_t k) { return k < 5 ? 0.0 : std::numeric_limits<double>::quiet_NaN(); });
  const RunResult r = simulate_sampled(spec, c);
  EXPECT_EQ(r.status, RunStatus::Diverged);
  EXPECT_NE(r.message.find("not finite"), std::string::npos) << r.message;
  EXPECT_EQ(r.trace.size(), 6u);
}

TEST(SampledLoop, SupplyPressureReachedStopsTheRun) {
  // 1e5 N on a closed valve needs P_L = F_L / A_p = 2.1e8 Pa > P_s to be held.
  SampledLoopSpec spec;
  spec.load.value_N = 1e5;
  spec.duration_s = 0.5;
  ScriptedController c(1e-3, [](std::size_t) { return 0.0; });
  const RunResult r = simulate_sampled(spec, c);
  EXPECT_EQ(r.status, RunStatus::Diverged);
  EXPECT_NE(r.message.find("|P_L| reached the supply pressure P_s"), std::string::npos) << r.message;
}

TEST(SampledLoop, RejectedSamplesAreCountedAndDoNotStopTheRun) {
  SampledLoopSpec spec = experiment_spec(0.1);
  ScriptedController c(
      1e-3, [](std::size_t) { return 0.0; },
      [](std::size_t k) { return k % 10 == 3 ? rt::Status::OutOfStroke : rt::Status::Ok; });
  const RunResult r = simulate_sampled(spec, c);
  EXPECT_EQ(r.status, RunStatus::Completed);
  EXPECT_EQ(r.trace.size(), 101u);
  EXPECT_EQ(r.stats.rejected_samples, 10u);
}

TEST(SampledLoop, ValidateNamesEverySettingAndRule) {
  auto msg = [](auto mutate) {
    SampledLoopSpec s;
    mutate(s);
    return s.validate();
  };
  EXPECT_EQ(SampledLoopSpec{}.validate(), "");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.duration_s = 0.0; }), "duration_s: must be finite and > 0 (got 0)");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.duration_s = NAN; }), "duration_s: must be finite and > 0 (got nan)");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.stroke_m = -1.0; }), "stroke_m: must be finite and > 0 (got -1)");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.x0[1] = INFINITY; }), "x0: must be finite");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.x0[0] = 0.05; }), "x0: |x1(0)| must be <= stroke_m");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.x0[2] = -12e6; }), "x0: |P_L(0)| must be < the true plant's P_s");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.integration.rel_tol = 0.0; }), "integration.rel_tol: must be in (0, 1) (got 0)");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.integration.rel_tol = 1.0; }), "integration.rel_tol: must be in (0, 1) (got 1)");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.integration.abs_tol = -1.0; }),
            "integration.abs_tol: must be finite and > 0 (got -1)");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.integration.initial_step_s = 0.0; }),
            "integration.initial_step_s: must be finite and > 0 (got 0)");
  // Component rules surface through the spec, named by its members.
  EXPECT_NE(msg([](SampledLoopSpec& s) { s.true_params.Vt_m3 = -1.0; }).find("true_params.Vt"), std::string::npos);
  EXPECT_NE(msg([](SampledLoopSpec& s) { s.nominal.m_kg = 0.0; }).find("nominal.m"), std::string::npos);
  EXPECT_NE(msg([](SampledLoopSpec& s) { s.friction.cs_m_per_s = 0.0; }).find("friction.cs"), std::string::npos);
  EXPECT_NE(msg([](SampledLoopSpec& s) { s.load.value_N = NAN; }).find("load.value_N"), std::string::npos);
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.position_sensor.adc_bits = -1; }),
            "position_sensor.adc_bits: must be in 0..31 (0 = ideal) (got -1)");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.pressure_sensor.noise_std_Pa = -1.0; }),
            "pressure_sensor.noise_std_Pa: must be finite and >= 0 (got -1)");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.valve_drive.dac_range_mA = 0.0; }),
            "valve_drive.dac_range_mA: must be finite and > 0 (got 0)");
  EXPECT_EQ(msg([](SampledLoopSpec& s) { s.spool.order = 3; }), "spool.order: must be in 0..2 (got 3)");
}

TEST(SampledLoop, SimulateRejectsInvalidSpecAndSampleTime) {
  SampledLoopSpec spec;
  spec.duration_s = 0.01;
  ScriptedController bad_ts(0.0, [](std::size_t) { return 0.0; });
  ScriptedController long_ts(0.02, [](std::size_t) { return 0.0; });
  ScriptedController nan_ts(NAN, [](std::size_t) { return 0.0; });
  for (rt::AxisController* c : std::initializer_list<rt::AxisController*>{&bad_ts, &long_ts, &nan_ts}) {
    try {
      (void)simulate_sampled(spec, *c);
      ADD_FAILURE() << "expected std::invalid_argument";
    } catch (const std::invalid_argument& e) {
      EXPECT_STREQ(e.what(), "the controller's sample_time_s: must be finite, > 0 and <= duration_s");
    }
  }
  spec.spool.order = 1;
  spec.spool.bandwidth_Hz = -5.0;
  ScriptedController ok(1e-3, [](std::size_t) { return 0.0; });
  EXPECT_THROW((void)simulate_sampled(spec, ok), std::invalid_argument);
  EXPECT_THROW(SampledPlant{spec}, std::invalid_argument);
}

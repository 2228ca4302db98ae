// SPDX-License-Identifier: BSD-3-Clause
// sim::simulate_continuous: the paper's simulations (Figs. 1-3) reproduced in continuous time,
// accuracy against the integration tolerance, a linear special case against its closed form,
// divergence and the settings' rules.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <unsupported/Eigen/MatrixFunctions>

#include "ehs/analysis/metrics.hpp"
#include "ehs/sim/continuous_loop.hpp"
#include "../../src/sim/ode.hpp"
#include "../../src/sim/ode_cvode.hpp"
#include "support/test_support.hpp"

using namespace ehs::sim;
using ehs::analysis::tracking_metrics;
using ehs::model::PlantParams;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

// docs/paper-deviations.md item 5: m +20 %, k -20 %, b -20 %, beta_e -20 %, Vt +20 %, Cd -20 %, w -20 % on the
// simulated plant; F_L = 1000 N from t = 0; friction (33) with the paper's values; observer
// bandwidth 5000 rad/s; gains (300, 500, 350, 1, 0.001); reference 0.02 sin(2 pi f t).
ContinuousLoopSpec paper_spec(double frequency_Hz) {
  ContinuousLoopSpec s;
  s.true_params = paper_uncertainty_pattern().apply(s.nominal);
  s.friction = FrictionParams{};
  s.load.kind = LoadKind::Constant;
  s.load.value_N = 1000.0;
  s.observer = ehs::rt::HgesoGains::from_bandwidth(5000.0);
  s.controller = ehs::rt::BacksteppingGains{};
  s.reference.kind = ehs::rt::ReferenceKind::Sine;
  s.reference.amplitude_m = 0.02;
  s.reference.frequency_Hz = frequency_Hz;
  return s;
}

ContinuousSimParams sim_for(double duration_s, ContinuousIntegrator integrator = ContinuousIntegrator::Dopri5) {
  ContinuousSimParams p;
  p.duration_s = duration_s;
  p.integrator = integrator;
  return p;
}

constexpr auto kCvode = ContinuousIntegrator::CvodeBdf;

double steady_peak(const ContinuousLoopSpec& spec, const ContinuousSimParams& sim) {
  const RunResult r = simulate_continuous(spec, sim);
  EXPECT_EQ(r.status, RunStatus::Completed) << r.message;
  return tracking_metrics(r.trace).steady_peak_error_m;
}

}  // namespace

// Fig. 1: 0.02 sin(pi t) for 4 s. Steady peak error (max |x1 - x1d| over the second half)
// <= 5 um (the independent reproduction quoted in docs/paper-deviations.md: 2.6 um), and larger without the nonlinear gain (8.4 um).
TEST(ContinuousLoop, Fig1SteadyPeakErrorAndTheNonlinearGain) {
  const ContinuousLoopSpec spec = paper_spec(0.5);
  const double with_gain = steady_peak(spec, sim_for(4.0));
  ContinuousLoopSpec off = spec;
  off.controller.k4 = 0.0;
  const double without = steady_peak(off, sim_for(4.0));
  std::printf("[ measured ] fig1 steady peak error %.3f um (k4 = 1), %.3f um (k4 = 0)\n", with_gain * 1e6,
              without * 1e6);
  EXPECT_LE(with_gain, 5e-6);
  EXPECT_GT(with_gain, 0.5e-6);  // a perfect score would mean the uncertainty is not applied
  EXPECT_GT(without, 1.5 * with_gain);
}

// Fig. 3: 0.02 sin(4 pi t) for 2 s. Steady peak error < 20 um, i.e. < 0.1 % of the amplitude.
TEST(ContinuousLoop, Fig3SteadyPeakErrorBelowAPerMilleOfTheAmplitude) {
  const double e = steady_peak(paper_spec(2.0), sim_for(2.0));
  std::printf("[ measured ] fig3 steady peak error %.3f um\n", e * 1e6);
  EXPECT_LT(e, 20e-6);
  EXPECT_GT(e, 1e-6);
}

// Tightening the tolerances tenfold changes the fig1 steady peak error by less than 1 %.
TEST(ContinuousLoop, Fig1SteadyPeakErrorIsConvergedInTheTolerance) {
  const ContinuousLoopSpec spec = paper_spec(0.5);
  ContinuousSimParams loose = sim_for(4.0), tight = sim_for(4.0);
  tight.rel_tol = loose.rel_tol / 10.0;
  tight.abs_tol = loose.abs_tol / 10.0;
  const double a = steady_peak(spec, loose), b = steady_peak(spec, tight);
  std::printf("[ measured ] fig1 steady peak error %.4f um (tol 1e-6), %.4f um (tol 1e-7): change %.3f %%\n",
              a * 1e6, b * 1e6, 100.0 * std::abs(a - b) / b);
  EXPECT_LT(std::abs(a - b), 0.01 * b);
}

// The paper's Fig. 2: the observer's z4_hat follows the true lumped disturbance z4 = d in the
// steady part, and z1, z2 are estimated closely. How closely is set by the observer: for a
// disturbance that ramps at rate dd/dt, the linear error dynamics of (38) with all poles at -w
// settle at e = -(A_a - L C)^-1 B dd/dt, i.e. e3 = L2/L4 dd/dt = 6 dd/dt / w^2 and
// e4 = L3/L4 dd/dt = 4 dd/dt / w. So the z3 and z4 errors are checked against the rate of d (from
// the trace), not against z3 itself (which is small here, 0.2 m/s^2, while dd/dt is ~ 3e5 m/s^4).
TEST(ContinuousLoop, Fig1TraceEstimatesFollowTheTruth) {
  const ContinuousLoopSpec spec = paper_spec(0.5);
  const double w = 5000.0;
  const RunResult r = simulate_continuous(spec, sim_for(4.0));
  ASSERT_EQ(r.status, RunStatus::Completed) << r.message;
  ASSERT_EQ(r.trace.size(), 4001u);
  EXPECT_GT(r.stats.steps, 0u);
  // docs/paper-deviations.md item 6: plant at rest, observer at (y(0), 0, 0, 0).
  const TraceRow& first = r.trace.front();
  EXPECT_EQ(first.t, 0.0);
  EXPECT_EQ(first.x1, 0.0);
  EXPECT_EQ(first.x2, 0.0);
  EXPECT_EQ(first.x3, 0.0);
  EXPECT_EQ(first.z1_hat, 0.0);
  EXPECT_EQ(first.z4_hat, 0.0);
  double s[4] = {0, 0, 0, 0}, n[4] = {0, 0, 0, 0}, sdd = 0;
  int rows = 0;
  for (std::size_t k = 0; k < r.trace.size(); ++k) {
    const TraceRow& row = r.trace[k];
    ASSERT_NEAR(row.t, 1e-3 * static_cast<double>(k), 1e-12);
    ASSERT_NEAR(row.x1d, 0.02 * std::sin(std::numbers::pi * row.t), 1e-15);
    ASSERT_EQ(row.y, row.x1);
    ASSERT_EQ(row.z1, row.x1);
    ASSERT_EQ(row.z2, row.x2);
    if (row.t < 2.0 || k + 1 == r.trace.size()) continue;
    const double err[4] = {row.z1 - row.z1_hat, row.z2 - row.z2_hat, row.z3 - row.z3_hat, row.z4 - row.z4_hat};
    const double tru[4] = {row.z1, row.z2, row.z3, row.z4};
    for (int i = 0; i < 4; ++i) {
      s[i] += err[i] * err[i];
      n[i] += tru[i] * tru[i];
    }
    const double dd = (r.trace[k + 1].z4 - r.trace[k - 1].z4) / 2e-3;
    sdd += dd * dd;
    ++rows;
  }
  double rms_err[4], rms[4];
  for (int i = 0; i < 4; ++i) {
    rms_err[i] = std::sqrt(s[i] / rows);
    rms[i] = std::sqrt(n[i] / rows);
  }
  const double rms_dd = std::sqrt(sdd / rows);
  std::printf("[ measured ] fig1 steady RMS estimation error / RMS truth: z1 %.2e, z2 %.2e, z3 %.2e, z4 %.2e;"
              " RMS z4 = %.3g m/s^3, RMS dz4/dt = %.3g m/s^4; e3 / (6 dd/w^2) = %.2f, e4 / (4 dd/w) = %.2f\n",
              rms_err[0] / rms[0], rms_err[1] / rms[1], rms_err[2] / rms[2], rms_err[3] / rms[3], rms[3], rms_dd,
              rms_err[2] / (6.0 * rms_dd / (w * w)), rms_err[3] / (4.0 * rms_dd / w));
  EXPECT_LT(rms_err[0], 1e-6 * rms[0]);
  EXPECT_LT(rms_err[1], 1e-3 * rms[1]);
  EXPECT_LT(rms_err[3], 0.02 * rms[3]);  // z4_hat follows z4 to ~0.3 %
  EXPECT_GT(rms[3], 1e3);                // d is far from zero under the uncertainty and load
  // The errors are the observer's lag behind a moving d, of the size the linear theory predicts
  // (measured ratios 1.00 and 1.17).
  EXPECT_LT(rms_err[2], 1.5 * 6.0 * rms_dd / (w * w));
  EXPECT_GT(rms_err[2], 0.7 * 6.0 * rms_dd / (w * w));
  EXPECT_LT(rms_err[3], 1.5 * 4.0 * rms_dd / w);
  EXPECT_GT(rms_err[3], 0.7 * 4.0 * rms_dd / w);
}

// A linear special case with a closed form: with zero current and no friction the plant (5)-(6)
// is linear, dx/dt = A x + c, with the constant load as the forcing c = (0, -F_L/m, 0). Integrate
// TruePlant::derivative with the project's ODE loop (on a scaled state, as the closed loop does)
// and compare with the exact solution from the matrix exponential of [[A, c], [0, 0]]. The error
// must fit the requested tolerance and fall when it is tightened.
TEST(ContinuousLoop, LinearOpenLoopMatchesMatrixExponential) {
  PlantParams p = Uncertainty{}.apply(PlantParams{});
  FrictionParams none;
  none.fv_Ns_per_m = none.fc_N = none.fs_N = 0.0;
  LoadParams load;
  load.value_N = 1000.0;
  const TruePlant plant(p, none, load);
  const auto& c = plant.coefficients();
  using S3 = std::array<double, 3>;
  const S3 scale{0.01, 0.01, 1e6};
  Eigen::Matrix4d Aa = Eigen::Matrix4d::Zero();  // augmented, in scaled coordinates
  Aa(0, 1) = scale[1] / scale[0];
  Aa(1, 0) = -c.a1 * scale[0] / scale[1];
  Aa(1, 1) = -c.a2;
  Aa(1, 2) = c.a3 * scale[2] / scale[1];
  Aa(1, 3) = -load.value_N * c.inv_m / scale[1];
  Aa(2, 1) = -c.h2 * scale[1] / scale[2];
  Aa(2, 2) = -c.h3;
  const S3 x0{0.01, 0.0, 2e6};
  const Eigen::Vector4d q0(x0[0] / scale[0], x0[1] / scale[1], x0[2] / scale[2], 1.0);

  auto max_error = [&](double tol, bool cvode) {
    auto rhs = [&](const S3& q, S3& dq, double t) {
      const S3 dx = plant.derivative({q[0] * scale[0], q[1] * scale[1], q[2] * scale[2]}, 0.0, t);
      for (int i = 0; i < 3; ++i) dq[i] = dx[i] / scale[i];
    };
    double worst = 0.0;
    std::size_t outputs = 0;
    auto on_output = [&](double t, const S3& q) {
      ++outputs;
      const Eigen::Matrix4d At = Aa * t;
      const Eigen::Vector4d exact = At.exp() * q0;
      for (int i = 0; i < 3; ++i) worst = std::max(worst, std::abs(q[i] - exact[i]));
    };
    auto never = [](double, const S3&) { return false; };
    const S3 start{q0[0], q0[1], q0[2]};
    const OdeTolerances ot{tol, tol, 1e-6};
    if (cvode) {
      S3 failed{};
      const CvodeStats st = integrate_dense_cvode<3>(rhs, start, 0.1, 1e-3, ot, CvodeSettings{}, on_output, never, failed);
      EXPECT_EQ(st.flag, 0) << st.flag_name << " " << st.solver_message;
      EXPECT_GT(st.steps, 0u);
    } else {
      (void)integrate_dense<3>(rhs, start, 0.1, 1e-3, ot, on_output, never);
    }
    EXPECT_EQ(outputs, 101u);
    return worst;
  };
  for (const bool cvode : {false, true}) {
    const double e6 = max_error(1e-6, cvode), e8 = max_error(1e-8, cvode), e10 = max_error(1e-10, cvode);
    std::printf("[ measured ] linear open loop (%s), max scaled error over 0.1 s: %.2e (tol 1e-6), %.2e (1e-8), "
                "%.2e (1e-10)\n",
                cvode ? "cvode_bdf" : "dopri5", e6, e8, e10);
    // A tolerance per method: BDF's global error is further above its local tolerance (measured:
    // 235x, 295x, 613x) than dopri5's (12x, 15x, 16x).
    const double factor = cvode ? 2000.0 : 100.0;
    EXPECT_LT(e6, factor * 1e-6) << cvode;
    EXPECT_LT(e8, factor * 1e-8) << cvode;
    EXPECT_LT(e10, factor * 1e-10) << cvode;
    EXPECT_LT(e8, e6 / 10.0) << cvode;
    EXPECT_LT(e10, e8 / 10.0) << cvode;
  }
}

// ---------------------------------------------------------------------------------------------
// CVODE (sim.integrator = "cvode_bdf") against dopri5: same outputs, same accuracy.

// Fig. 1 and fig. 3: the steady peak error with CVODE is within 1 % of dopri5's (measured: within
// 0.05 %), on the same output grid; steps and right-hand-side evaluations are counted.
TEST(ContinuousLoopCvode, MatchesDopri5OnFig1AndFig3) {
  for (const double f : {0.5, 2.0}) {
    const double duration = f < 1.0 ? 4.0 : 2.0;
    const RunResult a = simulate_continuous(paper_spec(f), sim_for(duration));
    const RunResult b = simulate_continuous(paper_spec(f), sim_for(duration, kCvode));
    ASSERT_EQ(a.status, RunStatus::Completed) << a.message;
    ASSERT_EQ(b.status, RunStatus::Completed) << b.message;
    ASSERT_EQ(a.trace.size(), b.trace.size());
    for (std::size_t k = 0; k < b.trace.size(); ++k) ASSERT_EQ(a.trace[k].t, b.trace[k].t) << k;
    EXPECT_EQ(b.trace.front().x1, 0.0);
    EXPECT_EQ(b.trace.front().z4_hat, 0.0);
    const double ea = tracking_metrics(a.trace).steady_peak_error_m, eb = tracking_metrics(b.trace).steady_peak_error_m;
    std::printf("[ measured ] %g Hz: steady peak error %.4f um (dopri5, %zu steps, %zu rhs), %.4f um (cvode_bdf, "
                "%zu steps, %zu rhs): %.3f %%\n",
                f, ea * 1e6, a.stats.steps, a.stats.rhs_evaluations, eb * 1e6, b.stats.steps, b.stats.rhs_evaluations,
                100.0 * std::abs(ea - eb) / ea);
    EXPECT_LT(std::abs(ea - eb), 0.01 * ea) << f;
    EXPECT_GT(b.stats.steps, 0u);
    EXPECT_GE(b.stats.rhs_evaluations, b.stats.steps);
    EXPECT_GT(a.stats.rhs_evaluations, a.stats.steps);
  }
}

// Tightening CVODE's tolerances tenfold changes the fig1 steady peak error by less than 1 %.
TEST(ContinuousLoopCvode, Fig1SteadyPeakErrorIsConvergedInTheTolerance) {
  ContinuousSimParams loose = sim_for(4.0, kCvode), tight = sim_for(4.0, kCvode);
  tight.rel_tol = loose.rel_tol / 10.0;
  tight.abs_tol = loose.abs_tol / 10.0;
  const double a = steady_peak(paper_spec(0.5), loose), b = steady_peak(paper_spec(0.5), tight);
  std::printf("[ measured ] cvode_bdf fig1 steady peak error %.4f um (tol 1e-6), %.4f um (tol 1e-7): change %.3f %%\n",
              a * 1e6, b * 1e6, 100.0 * std::abs(a - b) / b);
  EXPECT_LT(std::abs(a - b), 0.01 * b);
}

// ---------------------------------------------------------------------------------------------
// Divergence: the run stops with status Diverged and a message naming the time and the state.

// A stroke of 10 mm with a 20 mm sine: x1 crosses 0.01 m at t = asin(1/2)/pi = 1/6 s.
TEST(ContinuousLoop, LeavingTheStrokeStopsTheRun) {
  ContinuousSimParams sim = sim_for(4.0);
  sim.stroke_m = 0.01;
  const RunResult r = simulate_continuous(paper_spec(0.5), sim);
  ASSERT_EQ(r.status, RunStatus::Diverged);
  EXPECT_TRUE(contains(r.message, "stroke")) << r.message;
  EXPECT_TRUE(contains(r.message, "t = ")) << r.message;
  EXPECT_TRUE(contains(r.message, "x1 = ")) << r.message;
  EXPECT_TRUE(contains(r.message, "x3 = ")) << r.message;
  ASSERT_FALSE(r.trace.empty());
  EXPECT_NEAR(r.trace.back().t, 1.0 / 6.0, 0.01);
  double t_msg = -1.0;
  ASSERT_EQ(std::sscanf(r.message.c_str() + r.message.find("t = "), "t = %lf", &t_msg), 1) << r.message;
  EXPECT_NEAR(t_msg, 1.0 / 6.0, 0.01);
  EXPECT_LE(r.trace.back().t, t_msg);
}

// The same stop, the same message with CVODE: only the numbers after "t = " may differ.
TEST(ContinuousLoopCvode, LeavingTheStrokeStopsTheRunWithTheSameMessage) {
  ContinuousSimParams d = sim_for(4.0), c = sim_for(4.0, kCvode);
  d.stroke_m = c.stroke_m = 0.01;
  const RunResult a = simulate_continuous(paper_spec(0.5), d), b = simulate_continuous(paper_spec(0.5), c);
  ASSERT_EQ(a.status, RunStatus::Diverged);
  ASSERT_EQ(b.status, RunStatus::Diverged) << b.message;
  const std::string head = "simulation stopped: piston left the stroke (|x1| > stroke_m) at t = ";
  EXPECT_EQ(a.message.substr(0, head.size()), head) << a.message;
  EXPECT_EQ(b.message.substr(0, head.size()), head) << b.message;
  EXPECT_TRUE(contains(b.message, "x1 = ")) << b.message;
  EXPECT_TRUE(contains(b.message, "z_hat = ")) << b.message;
  double t_msg = -1.0;
  ASSERT_EQ(std::sscanf(b.message.c_str() + b.message.find("t = "), "t = %lf", &t_msg), 1) << b.message;
  EXPECT_NEAR(t_msg, 1.0 / 6.0, 0.01);
  ASSERT_FALSE(b.trace.empty());
  EXPECT_LE(b.trace.back().t, t_msg);
  EXPECT_NEAR(b.trace.back().t, 1.0 / 6.0, 0.01);
}

TEST(ContinuousLoopCvode, OverloadStopsTheRunWithTheSameMessage) {
  ContinuousLoopSpec spec = paper_spec(0.5);
  spec.load.value_N = 1e4;
  const RunResult a = simulate_continuous(spec, sim_for(1.0)), b = simulate_continuous(spec, sim_for(1.0, kCvode));
  std::printf("[ measured ] overload, cvode_bdf: %s\n", b.message.c_str());
  ASSERT_EQ(a.status, RunStatus::Diverged);
  ASSERT_EQ(b.status, RunStatus::Diverged) << b.message;
  const std::string head = "simulation stopped: |P_L| reached the supply pressure P_s at t = ";
  EXPECT_EQ(a.message.substr(0, head.size()), head) << a.message;
  EXPECT_EQ(b.message.substr(0, head.size()), head) << b.message;
  EXPECT_LT(b.trace.size(), 1001u);
}

// CVODE giving up (here: a tolerance below what double precision can deliver, which CVODE refuses
// with CV_TOO_MUCH_ACC) ends the run as Diverged, naming the CVODE flag, the time and the state;
// no exception.
TEST(ContinuousLoopCvode, SolverFailureEndsTheRunNamingTheFlag) {
  ContinuousSimParams sim = sim_for(4.0, kCvode);
  sim.rel_tol = sim.abs_tol = 1e-20;
  RunResult r;
  ASSERT_NO_THROW(r = simulate_continuous(paper_spec(0.5), sim));
  std::printf("[ measured ] %s\n", r.message.c_str());
  ASSERT_EQ(r.status, RunStatus::Diverged);
  EXPECT_TRUE(contains(r.message, "simulation stopped: the integrator CVODE failed (CV_TOO_MUCH_ACC) at t = "))
      << r.message;
  EXPECT_TRUE(contains(r.message, "x1 = ")) << r.message;
  EXPECT_TRUE(contains(r.message, "z_hat = ")) << r.message;
  double t_msg = -1.0;
  ASSERT_EQ(std::sscanf(r.message.c_str() + r.message.find("t = "), "t = %lf", &t_msg), 1) << r.message;
  EXPECT_GE(t_msg, 0.0);
  EXPECT_LT(t_msg, 4.0);
  ASSERT_FALSE(r.trace.empty());
  EXPECT_LE(r.trace.back().t, t_msg);
}

// A load the piston cannot hold (A_p P_s = 5.8 kN < 10 kN): it is pushed back, compresses the oil,
// and the load pressure reaches the supply pressure (measured: at t = 0.53 ms, x3 = 1.203e7 Pa).
TEST(ContinuousLoop, OverloadStopsTheRun) {
  ContinuousLoopSpec spec = paper_spec(0.5);
  spec.load.value_N = 1e4;
  const RunResult r = simulate_continuous(spec, sim_for(1.0));
  std::printf("[ measured ] overload: %s\n", r.message.c_str());
  ASSERT_EQ(r.status, RunStatus::Diverged);
  EXPECT_TRUE(contains(r.message, "P_s")) << r.message;
  EXPECT_TRUE(contains(r.message, "t = ")) << r.message;
  EXPECT_TRUE(contains(r.message, "x3 = ")) << r.message;
  EXPECT_TRUE(contains(r.message, "z_hat = ")) << r.message;
  EXPECT_LT(r.trace.size(), 1001u);
}

// ---------------------------------------------------------------------------------------------
// Settings: invalid ones throw std::invalid_argument naming the field; one test per rule of
// ContinuousSimParams::validate, then one per component of the spec.

namespace {
std::string thrown_by(const ContinuousLoopSpec& spec, const ContinuousSimParams& sim) {
  try {
    (void)simulate_continuous(spec, sim);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no std::invalid_argument)";
}
}  // namespace

TEST(ContinuousLoop, RejectsBadDuration) {
  for (double bad : {0.0, -1.0, kNaN, kInf}) {
    ContinuousSimParams sim = sim_for(1.0);
    sim.duration_s = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(paper_spec(0.5), sim), "duration", "must be"))
        << bad;
  }
}

TEST(ContinuousLoop, RejectsBadRelTol) {
  for (double bad : {0.0, -1e-6, 1.0, kNaN}) {
    ContinuousSimParams sim = sim_for(1.0);
    sim.rel_tol = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(paper_spec(0.5), sim), "rel_tol", "must be in (0, 1)"))
        << bad;
  }
}

TEST(ContinuousLoop, RejectsBadAbsTol) {
  for (double bad : {0.0, -1e-6, kNaN, kInf}) {
    ContinuousSimParams sim = sim_for(1.0);
    sim.abs_tol = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(paper_spec(0.5), sim), "abs_tol", "must be")) << bad;
  }
}

TEST(ContinuousLoop, RejectsBadOutputInterval) {
  for (double bad : {0.0, -1e-3, 1.5, kNaN}) {  // 1.5 s > the 1 s duration
    ContinuousSimParams sim = sim_for(1.0);
    sim.output_interval_s = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(paper_spec(0.5), sim), "output_interval", "must be"))
        << bad;
  }
}

TEST(ContinuousLoop, RejectsBadStroke) {
  for (double bad : {0.0, -0.043, kNaN, kInf}) {
    ContinuousSimParams sim = sim_for(1.0);
    sim.stroke_m = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(paper_spec(0.5), sim), "stroke", "must be")) << bad;
  }
}

TEST(ContinuousLoop, RejectsBadIntegratorAndCvodeSettings) {
  const auto bad = [](auto edit) {
    ContinuousSimParams sim = sim_for(1.0, kCvode);
    edit(sim);
    return thrown_by(paper_spec(0.5), sim);
  };
  using P = ContinuousSimParams&;
  EXPECT_TRUE(ehs::test::names_field_and_rule(bad([](P s) { s.integrator = static_cast<ContinuousIntegrator>(7); }),
                                              "integrator", "must be one of: dopri5, cvode_bdf"));
  for (int order : {0, 6}) {
    EXPECT_TRUE(ehs::test::names_field_and_rule(bad([order](P s) { s.cvode.max_order = order; }), "cvode.max_order",
                                                "must be in 1..5"))
        << order;
  }
  for (double h : {-1e-3, kNaN, kInf}) {
    EXPECT_TRUE(ehs::test::names_field_and_rule(bad([h](P s) { s.cvode.max_step_s = h; }), "cvode.max_step_s",
                                                "must be finite and >= 0"))
        << h;
    EXPECT_TRUE(ehs::test::names_field_and_rule(bad([h](P s) { s.cvode.initial_step_s = h; }),
                                                "cvode.initial_step_s", "must be finite and >= 0"))
        << h;
  }
  // Upper bounds too: the values are handed to CVODE as int / long.
  for (std::int64_t n : {std::int64_t{0}, std::int64_t{1001}, std::int64_t{1} << 40}) {
    EXPECT_TRUE(ehs::test::names_field_and_rule(bad([n](P s) { s.cvode.max_nonlinear_iterations = n; }),
                                                "cvode.max_nonlinear_iterations", "must be in 1..1000"))
        << n;
  }
  for (std::int64_t n : {std::int64_t{0}, std::int64_t{1000000001}}) {
    EXPECT_TRUE(ehs::test::names_field_and_rule(bad([n](P s) { s.cvode.jacobian_every_steps = n; }),
                                                "cvode.jacobian_every_steps", "must be in 1..1000000000"))
        << n;
    EXPECT_TRUE(ehs::test::names_field_and_rule(bad([n](P s) { s.cvode.setup_every_steps = n; }),
                                                "cvode.setup_every_steps", "must be in 1..1000000000"))
        << n;
  }
  EXPECT_TRUE(ehs::test::names_field_and_rule(
      bad([](P s) { s.cvode.linear_solver = static_cast<ehs::sim::CvodeLinearSolver>(9); }), "cvode.linear_solver",
      "must be one of: eigen_lu, sundials_dense"));
}

TEST(ContinuousLoop, RejectsEachInvalidComponentOfTheSpec) {
  const ContinuousSimParams sim = sim_for(1.0);
  ContinuousLoopSpec s = paper_spec(0.5);
  s.observer.l = {2.96e2, -2.66e6, -5.16e8, -2.59e7};  // Table I as printed
  s.observer.epsilon = 0.1;
  EXPECT_TRUE(contains(thrown_by(s, sim), "not Hurwitz")) << thrown_by(s, sim);
  s = paper_spec(0.5);
  s.nominal.m_kg = -10.0;
  EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(s, sim), "nominal.m", "must be finite and > 0"));
  s = paper_spec(0.5);
  s.true_params.Ps_Pa = 0.0;
  EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(s, sim), "true_params.Ps", "must be in [1e+05, 1e+08]"));
  s = paper_spec(0.5);
  s.friction.cs_m_per_s = 0.0;
  EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(s, sim), "friction.cs", "must be"));
  s = paper_spec(0.5);
  s.load.value_N = kNaN;
  EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(s, sim), "load.value", "must be finite"));
  s = paper_spec(0.5);
  s.controller.k2 = 0.0;
  EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(s, sim), "controller.k2", "must be"));
  s = paper_spec(0.5);
  s.reference.amplitude_m = kInf;
  EXPECT_TRUE(ehs::test::names_field_and_rule(thrown_by(s, sim), "reference.amplitude", "must be finite"));
}

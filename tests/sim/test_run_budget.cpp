// SPDX-License-Identifier: BSD-3-Clause
// Step and wall-time budgets of the simulators (ehs/sim/run_budget.hpp): a run that would take
// many minutes stops within a second with status Diverged and a message naming the key.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "ehs/rt/pid.hpp"
#include "ehs/sim/continuous_loop.hpp"
#include "ehs/sim/run_budget.hpp"
#include "ehs/sim/sampled_loop.hpp"

namespace {

using namespace ehs;

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

TEST(RunBudget, CountsStepsAgainstRatePerSimulatedSecond) {
  sim::RunBudget b(1000.0, std::numeric_limits<double>::infinity(), 2.0);  // 2000 + 1000 steps
  EXPECT_FALSE(b.exhausted(3000));
  EXPECT_TRUE(b.exhausted(3001));
  EXPECT_TRUE(contains(b.message(), "sim.max_steps_per_s = 1000")) << b.message();
}

TEST(RunBudget, WallTime) {
  sim::RunBudget b(1e12, 1e-9, 1.0);
  bool spent = false;
  for (std::size_t k = 1; k < 1000 && !spent; ++k) spent = b.exhausted(k);
  EXPECT_TRUE(spent);
  EXPECT_TRUE(contains(b.message(), "sim.max_wall_time_s")) << b.message();
}

// A leakage 1e10 times Table I's makes the loop so stiff that dopri5 needs millions of steps
// per simulated millisecond.
sim::ContinuousLoopSpec stiff_spec() {
  sim::ContinuousLoopSpec spec;
  spec.nominal.Cil_m5_per_Ns = 1e-3;
  spec.true_params = spec.nominal;
  spec.observer = rt::HgesoGains::from_bandwidth(5000.0);
  return spec;
}

TEST(RunBudget, ContinuousDopri5StopsOnTheStepBudget) {
  sim::ContinuousSimParams sim;
  sim.duration_s = 0.05;
  sim.integrator = sim::ContinuousIntegrator::Dopri5;
  sim.max_steps_per_s = 1e6;  // 51000 steps
  const auto t0 = std::chrono::steady_clock::now();
  const sim::RunResult r = sim::simulate_continuous(stiff_spec(), sim);
  EXPECT_LT(seconds_since(t0), 5.0);
  EXPECT_EQ(r.status, sim::RunStatus::Diverged);
  EXPECT_TRUE(contains(r.message, "integrator step budget spent")) << r.message;
  EXPECT_TRUE(contains(r.message, "sim.max_steps_per_s")) << r.message;
  EXPECT_LE(r.stats.steps, 51001u + 1u);
}

TEST(RunBudget, ContinuousWallTimeBudget) {
  sim::ContinuousSimParams sim;
  sim.duration_s = 0.05;
  sim.integrator = sim::ContinuousIntegrator::Dopri5;
  sim.max_steps_per_s = 1e12;
  sim.max_wall_time_s = 0.2;
  const auto t0 = std::chrono::steady_clock::now();
  const sim::RunResult r = sim::simulate_continuous(stiff_spec(), sim);
  EXPECT_LT(seconds_since(t0), 5.0);
  EXPECT_EQ(r.status, sim::RunStatus::Diverged);
  EXPECT_TRUE(contains(r.message, "sim.max_wall_time_s = 0.2 s")) << r.message;
}

TEST(RunBudget, ContinuousRunWithinTheBudgetIsUntouched) {
  sim::ContinuousLoopSpec spec;
  spec.observer = rt::HgesoGains::from_bandwidth(5000.0);
  sim::ContinuousSimParams sim;
  sim.duration_s = 0.5;
  sim.integrator = sim::ContinuousIntegrator::Dopri5;  // ~10^4 steps here
  const sim::RunResult r = sim::simulate_continuous(spec, sim);
  EXPECT_EQ(r.status, sim::RunStatus::Completed) << r.message;
  sim.max_steps_per_s = 1.0;  // 1000.5 steps: fewer than the run needs
  const sim::RunResult s = sim::simulate_continuous(spec, sim);
  EXPECT_GT(r.stats.steps, 1001u);
  EXPECT_EQ(s.status, sim::RunStatus::Diverged);
}

TEST(RunBudget, SampledLoopStopsOnTheStepBudget) {
  sim::SampledLoopSpec spec;
  spec.nominal.Cil_m5_per_Ns = 1e-3;
  spec.true_params = spec.nominal;
  spec.duration_s = 0.05;
  spec.integration.max_steps_per_s = 1e6;
  rt::PidControllerParams p;
  p.axis.sample_time_s = 1e-3;
  p.pid.kp = 100.0;
  rt::PidController c(p);
  const auto t0 = std::chrono::steady_clock::now();
  const sim::RunResult r = sim::simulate_sampled(spec, c);
  EXPECT_LT(seconds_since(t0), 5.0);
  EXPECT_EQ(r.status, sim::RunStatus::Diverged);
  EXPECT_TRUE(contains(r.message, "integrator step budget spent")) << r.message;
  EXPECT_LE(r.stats.steps + r.stats.rejected_steps, 51001u + 1u);
}

TEST(RunBudget, SampledSampleCountIsBoundedBeforeTheRun) {
  sim::SampledLoopSpec spec;
  spec.duration_s = 1e300;
  rt::PidControllerParams p;
  p.axis.sample_time_s = 1e-3;
  rt::PidController c(p);
  try {
    (void)sim::simulate_sampled(spec, c);
    FAIL() << "accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(contains(e.what(), "sample_time_s")) << e.what();
    EXPECT_TRUE(contains(e.what(), "more than max_trace_rows")) << e.what();
  }
}

TEST(RunBudget, ContinuousInitialStateIsChecked) {
  sim::ContinuousLoopSpec spec;
  spec.observer = rt::HgesoGains::from_bandwidth(5000.0);
  sim::ContinuousSimParams sim;
  sim.duration_s = 0.01;
  spec.x0 = {0.0, 0.0, spec.true_params.Ps_Pa};  // load pressure at the supply pressure
  EXPECT_THROW((void)sim::simulate_continuous(spec, sim), std::invalid_argument);
  spec.x0 = {0.0, std::nan(""), 0.0};
  EXPECT_THROW((void)sim::simulate_continuous(spec, sim), std::invalid_argument);
  spec.x0 = {0.1, 0.0, 0.0};  // beyond the stroke
  EXPECT_THROW((void)sim::simulate_continuous(spec, sim), std::invalid_argument);
}

}  // namespace

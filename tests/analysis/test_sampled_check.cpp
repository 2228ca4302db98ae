// SPDX-License-Identifier: BSD-3-Clause
// The pre-flight check's linearisation (ehs/analysis/sampled_check.hpp): the one-sample map is
// the loop that runs, its radius separates designs the simulation separates.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>

#include "ehs/analysis/sampled_check.hpp"
#include "ehs/sim/true_plant.hpp"

namespace {

using ehs::analysis::CheckVerdict;

struct Loop {
  ehs::rt::HgesoControllerParams p;
  ehs::sim::SampledLoopSpec spec;
};

/// The 1 kHz experiment with an ideal ADC (the map leaves quantisation out).
Loop experiment(double duration_s = 1.0) {
  Loop s;
  s.spec.nominal = s.p.plant;
  s.spec.true_params = ehs::sim::paper_uncertainty_pattern().apply(s.p.plant);
  s.spec.duration_s = duration_s;
  s.spec.integration.rel_tol = 1e-10;
  s.spec.integration.abs_tol = 1e-10;
  return s;
}

TEST(SampledCheck, OneSampleMapReproducesTheSimulatedLoop) {
  for (const auto& [delay, spool] : {std::pair{false, 0}, {true, 0}, {false, 2}}) {
    Loop s = experiment(0.5);
    s.spec.computation_delay = delay;
    s.spec.spool.order = spool;  // second-order spool at 200 Hz: its state is part of the map
    const ehs::analysis::SampledLoopLinearisation lin(s.p, s.spec, /*along_reference=*/false);
    ASSERT_EQ(lin.trajectory().status, ehs::sim::RunStatus::Completed);
    for (std::size_t k : {50u, 200u, 400u}) {
      const auto next = lin.map_from_trajectory(k);
      const auto want = lin.state_at(k + 1);
      ASSERT_EQ(next.size(), want.size());
      EXPECT_NEAR(next[0], want[0], 1e-9) << "x1, k = " << k;
      EXPECT_NEAR(next[1], want[1], 1e-7) << "x2, k = " << k;
      EXPECT_NEAR(next[2], want[2], 1e-1 + 1e-7 * std::abs(want[2])) << "x3, k = " << k;
      const std::size_t obs = 3 + static_cast<std::size_t>(spool);
      for (std::size_t i = 3; i < obs; ++i) {
        EXPECT_NEAR(next[i], want[i], 1e-6 * (1.0 + std::abs(want[i]))) << "spool " << i - 3 << ", k = " << k;
      }
      for (std::size_t i = obs; i < obs + 4; ++i) {
        EXPECT_NEAR(next[i], want[i], 1e-6 * (1.0 + std::abs(want[i]))) << "z_hat " << i - obs << ", k = " << k;
      }
      // The command the law computes: the controller's own (unsaturated here: |u| << 50 mA).
      EXPECT_NEAR(next[obs + 4], want[obs + 4], 1e-6 * (1.0 + std::abs(want[obs + 4]))) << "command, k = " << k;
    }
  }
}

TEST(SampledCheck, RadiusSeparatesTheObserverBandwidths) {
  Loop good = experiment();
  Loop bad = experiment();
  bad.p.observer.bandwidth_rad_s = 1000.0;  // diverges / limit-cycles in simulation (1.6 mm)
  ehs::analysis::SampledCheckOptions o;
  o.points = 40;
  o.margins = false;
  o.simulate = false;
  const auto rg = ehs::analysis::check_sampled_loop(good.p, good.spec, o);
  const auto rb = ehs::analysis::check_sampled_loop(bad.p, bad.spec, o);
  EXPECT_LT(rg.max_spectral_radius, 0.95);
  EXPECT_GT(rb.max_spectral_radius, 1.05);
  EXPECT_EQ(rg.verdict, CheckVerdict::Stable);
  EXPECT_EQ(rb.verdict, CheckVerdict::Unstable);
}

TEST(SampledCheck, GainMarginBracketsTheNominalAndCrossesOne) {
  Loop s = experiment();
  ehs::analysis::SampledCheckOptions o;
  o.points = 20;
  o.margin_points = 10;
  o.simulate = false;
  const auto r = ehs::analysis::check_sampled_loop(s.p, s.spec, o);
  ASSERT_LT(r.max_spectral_radius, 1.0);
  EXPECT_LT(r.gain_margin_low, 1.0);
  EXPECT_GT(r.gain_margin_high, 1.0);
  EXPECT_GT(r.delay_margin_s, 0.0);
  // Just beyond the upper gain margin the loop is unstable at some point of the trajectory.
  const ehs::analysis::SampledLoopLinearisation lin(s.p, s.spec, true, false);
  double worst = 0.0;
  for (std::size_t k = 100; k < lin.usable_samples(); k += 20) {
    worst = std::max(worst, lin.spectral_radius(k, r.gain_margin_high * 1.1, lin.base_delay_s()));
  }
  EXPECT_GT(worst, 1.0);
}

TEST(SampledCheck, RulesNameTheSetting) {
  Loop s = experiment();
  s.p.axis.sample_time_s = 0.002;
  s.p.gains.k2 = 600.0;
  const auto rules = ehs::analysis::sampled_rules(s.p, s.spec);
  bool nyquist = false, k2 = false;
  for (const auto& r : rules) {
    nyquist = nyquist || r.rfind("axis.sample_time_s:", 0) == 0;
    k2 = k2 || r.rfind("controller.k2:", 0) == 0;
  }
  EXPECT_TRUE(nyquist);
  EXPECT_TRUE(k2);
  EXPECT_TRUE(ehs::analysis::sampled_rules(experiment().p, experiment().spec).empty());
}

// k_d unbounded at 1 kHz (kappa = inf: the paper's (13) without the sampled bound): the check
// names it as a broken rule and finds the loop unstable; the simulated run leaves the stroke or the
// supply pressure, or ends millimetres off (tests/cli/cli_design_test.py runs both through ehs).
TEST(SampledCheck, UnboundedNonlinearGainIsUnstable) {
  Loop s = experiment(2.0);
  s.p.kappa = std::numeric_limits<double>::infinity();
  ASSERT_EQ(s.p.validate(), "");
  EXPECT_TRUE(std::isinf(s.p.kd_bound_rad_s()));
  bool named = false;
  for (const auto& r : ehs::analysis::sampled_rules(s.p, s.spec)) named = named || r.rfind("controller.kappa: inf", 0) == 0;
  EXPECT_TRUE(named);
  ehs::analysis::SampledCheckOptions o;
  o.points = 40;
  o.margins = false;
  o.simulate = false;
  const auto r = ehs::analysis::check_sampled_loop(s.p, s.spec, o);
  EXPECT_GT(r.max_spectral_radius, 2.0);
  EXPECT_EQ(r.verdict, CheckVerdict::Unstable);
  // kappa in (1, inf) stays refused: only "no bound" is the paper's law.
  s.p.kappa = 1.5;
  EXPECT_NE(s.p.validate().find("kappa: must be in (0, 1] (inf = no bound) (got 1.5)"), std::string::npos) << s.p.validate();
}

}  // namespace

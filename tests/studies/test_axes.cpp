// SPDX-License-Identifier: BSD-3-Clause
// The two-chamber plant through scenarios: the paper's (6) as its limit over fig1 and fig3
// (continuous loop), the end stops of a run commanded beyond the stroke, the trace's chamber
// columns, and the rules of [true_plant].
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "ehs/studies/design.hpp"
#include "ehs/studies/runner.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/results/trace_columns.hpp"

namespace ehs::test_io {
using namespace ehs::scenario;
using namespace ehs::results;
using namespace ehs::studies;
namespace {

std::string paper(const std::string& name) { return std::string(EHS_SOURCE_DIR) + "/scenarios/paper/" + name; }

/// The limit settings of sim/two_chamber.hpp's header, as overrides.
std::vector<Override> limit_overrides() {
  return {{"true_plant.model", "two_chamber"},
          {"true_plant.cylinder.chamber_volumes", "mid_stroke"}};  // stops at +-43 mm: never reached
}

struct LimitCase {
  const char* file;
};

class TwoChamberLimit : public testing::TestWithParam<LimitCase> {};

TEST_P(TwoChamberLimit, EqualsTheLoadPressureModel) {
  // Both integrated tightly (CVODE BDF at 1e-11): the two ODEs differ (8 and 7 states), so their
  // difference is the integration error, far below the limit's tolerances.
  const std::vector<Override> tight{{"sim.rel_tol", "1e-11"}, {"sim.abs_tol", "1e-11"}};
  std::vector<Override> two = limit_overrides();
  two.insert(two.end(), tight.begin(), tight.end());
  const Scenario s6 = load_scenario(paper(GetParam().file), tight);
  const Scenario s2 = load_scenario(paper(GetParam().file), two);
  const RunOutcome o6 = run_scenario(s6), o2 = run_scenario(s2);
  ASSERT_EQ(o6.result.status, sim::RunStatus::Completed) << o6.result.message;
  ASSERT_EQ(o2.result.status, sim::RunStatus::Completed) << o2.result.message;
  const auto& a = o6.result.trace;
  const auto& b = o2.result.trace;
  ASSERT_EQ(a.size(), b.size());
  const double stroke = 2.0 * s6.axis.stroke_m;  // the rig's full stroke
  double max_PL = 0.0, dx = 0.0, dp = 0.0, dsum = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    max_PL = std::max(max_PL, std::abs(a[k].x3));
    dx = std::max(dx, std::abs(a[k].x1 - b[k].x1));
    dp = std::max(dp, std::abs(a[k].x3 - b[k].x3));
    dsum = std::max(dsum, std::abs(b[k].p_A + b[k].p_B - s2.uncertainty.apply(s2.plant).Ps_Pa));
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3g", dx / stroke);
  RecordProperty("x_error_relative_to_stroke", buf);
  std::snprintf(buf, sizeof buf, "%.3g", dp / max_PL);
  RecordProperty("pressure_error_relative", buf);
  EXPECT_LE(dx / stroke, 1e-9) << "max |x1 difference| " << dx << " m";
  EXPECT_LE(dp / max_PL, 1e-6) << "max |P_L difference| " << dp << " Pa of " << max_PL;
  EXPECT_LE(dsum / max_PL, 1e-6) << "p_A + p_B drifted from P_s by " << dsum << " Pa";
}

INSTANTIATE_TEST_SUITE_P(PaperScenarios, TwoChamberLimit,
                         testing::Values(LimitCase{"fig1_sine.toml"}, LimitCase{"fig3_fast_sine.toml"}),
                         [](const auto& info) { return std::string(info.param.file).substr(0, 4); });

TEST(TwoChamberRuns, EndStopsHoldARunCommandedBeyondTheStroke) {
  // The cylinder's stroke 2 x 15 mm, the reference 20 mm: commanded 5 mm beyond each end.
  const Scenario s = load_scenario(paper("experiment_1khz.toml"),
                                   {{"true_plant.model", "two_chamber"}, {"true_plant.cylinder.stroke_m", "0.03"}});
  const RunOutcome o = run_scenario(s);
  // Completed, or stopped with a named reason: never NaN in the trace.
  if (o.result.status != sim::RunStatus::Completed) {
    EXPECT_NE(o.result.message.find("simulation stopped"), std::string::npos) << o.result.message;
  }
  const auto& tr = o.result.trace;
  ASSERT_GT(tr.size(), 3000u);
  const double half = 0.015;
  const model::PlantParams tp = s.uncertainty.apply(s.plant);
  double worst = 0.0, v_max = 0.0, min_push = 0.0, contact = 0.0;
  for (const auto& r : tr) {
    for (std::size_t c = 0; c < sim::kTraceColumnCount; ++c) ASSERT_TRUE(std::isfinite(sim::trace_value(r, c)));
    worst = std::max(worst, std::abs(r.x1) - half);
    v_max = std::max(v_max, std::abs(r.x2));
    min_push = std::min(min_push, -r.F_stop * std::copysign(1.0, r.x1));  // >= 0: it never pulls
    contact = std::max(contact, std::abs(r.F_stop));
  }
  // The stated penetration bound: twice the static penetration under the largest force
  // (P_s A_A and the load) plus the approach's kinetic energy, v_max sqrt(m / k_s).
  const double k_s = s.true_plant.end_stops.stiffness_N_per_m;
  const double bound =
      2.0 * (tp.Ps_Pa * tp.Ap_m2 + std::abs(s.load.value_N)) / k_s + v_max * std::sqrt(tp.m_kg / k_s);
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.3g (bound %.3g)", worst, bound);
  RecordProperty("max_penetration_m", buf);
  EXPECT_GT(worst, 0.0) << "the piston must reach the stops";
  EXPECT_LE(worst, bound) << "penetration " << worst << " m, bound " << bound << " m";
  EXPECT_GE(min_push, 0.0);
  EXPECT_GT(contact, 100.0);
}

TEST(TwoChamberRuns, TraceHasTheChamberColumnsOnlyForTheTwoChamberPlant) {
  const Scenario a = load_scenario(paper("experiment_1khz.toml"));
  const Scenario b = load_scenario(paper("experiment_1khz.toml"), {{"true_plant.model", "two_chamber"}});
  EXPECT_EQ(trace_columns(a).size(), sim::kBaseTraceColumnCount);
  const auto cols = trace_columns(b);
  ASSERT_EQ(cols.size(), sim::kTraceColumnCount);
  EXPECT_EQ(cols[16].name, "p_A");
  EXPECT_EQ(cols[18].unit, "N");
}

TEST(TwoChamberRuns, ScenarioRulesNameTheKey) {
  auto refused = [](const std::vector<Override>& o) {
    try {
      (void)load_scenario(paper("experiment_1khz.toml"), o);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused({{"true_plant.model", "three_chamber"}}).find("true_plant.model: \"three_chamber\" is not allowed; one of: load_pressure, two_chamber"), std::string::npos)
      << refused({{"true_plant.model", "three_chamber"}});
  EXPECT_NE(refused({{"true_plant.model", "two_chamber"}, {"true_plant.cylinder.stroke_m", "0.6"}})
                .find("true_plant.cylinder.dead_volume_A_m3: derived from plant.Vt"),
            std::string::npos);
  EXPECT_NE(refused({{"true_plant.fluid.air_fraction", "0.5"}}).find("true_plant.fluid.air_fraction: must be in [0, 0.2]"),
            std::string::npos);
  EXPECT_NE(refused({{"sim.delay_samples", "-1"}}).find("sim.delay_samples: must be in 0..1000"), std::string::npos);
  EXPECT_NE(refused({{"plant.area_ratio", "1.5"}}).find("plant.area_ratio: must be in (0, 1]"), std::string::npos)
      << refused({{"plant.area_ratio", "1.5"}});
}

}  // namespace
}  // namespace ehs::test_io

namespace ehs::test_io {
using namespace ehs::scenario;
using namespace ehs::results;
using namespace ehs::studies;
namespace {

std::string axis(const std::string& name) { return std::string(EHS_SOURCE_DIR) + "/scenarios/axes/" + name; }

TEST(Axes, SingleRodAxisTracksTheSlowSineWithin50um) {
  const Scenario s = load_scenario(axis("single_rod_1khz.toml"));
  ASSERT_EQ(s.true_plant.model, sim::PlantModel::TwoChamber);
  ASSERT_LT(s.plant.area_ratio, 1.0);
  const RunOutcome o = run_scenario(s);
  ASSERT_EQ(o.result.status, sim::RunStatus::Completed) << o.result.message;
  EXPECT_LE(o.metrics.steady_peak_error_m, 50e-6);
  EXPECT_LT(o.metrics.max_abs_current_mA, s.axis.rated_current_mA);
}

TEST(Axes, CheckSaysStableExactlyWhereTheSingleRodRunTracks) {
  // Twelve variants of the single-rod axis (valve bandwidth, air, reference frequency) with the
  // shipped design, and two with the controller's input gain factor at 1 (which saturates and
  // chatters): `ehs check`'s verdict is "stable" exactly where the simulation tracks (completes,
  // steady peak under 0.5 mm, current below rated), else "unstable".
  struct Case {
    std::vector<Override> o;
  };
  std::vector<Case> cases;
  for (const char* valve : {"100", "150", "200"}) {
    for (const char* air : {"0.005", "0.01"}) {
      for (const char* f : {"0.25", "0.5"}) {
        cases.push_back({{{"actuator.spool.bandwidth_Hz", valve}, {"true_plant.fluid.air_fraction", air},
                          {"reference.frequency_Hz", f}}});
      }
    }
  }
  cases.push_back({{{"controller.input_gain_factor", "1"}}});
  cases.push_back({{{"controller.input_gain_factor", "1"}, {"actuator.spool.bandwidth_Hz", "200"}}});
  int tracking = 0, agree = 0;
  for (const auto& c : cases) {
    const Scenario s = load_scenario(axis("single_rod_1khz.toml"), c.o);
    const RunOutcome o = run_scenario(s);
    const bool tracks = o.result.status == sim::RunStatus::Completed && o.metrics.steady_peak_error_m < 0.5e-3 &&
                        o.metrics.max_abs_current_mA < s.axis.rated_current_mA;
    const analysis::SampledCheckReport r = check_scenario(s);
    std::string label;
    for (const auto& x : c.o) label += x.key + "=" + x.value + " ";
    const auto want = tracks ? analysis::CheckVerdict::Stable : analysis::CheckVerdict::Unstable;
    EXPECT_EQ(r.verdict, want) << label << "steady peak " << o.metrics.steady_peak_error_m * 1e6
                               << " um, radius " << r.max_spectral_radius;
    tracking += tracks ? 1 : 0;
    agree += r.verdict == want ? 1 : 0;
  }
  EXPECT_EQ(tracking, 12);
  RecordProperty("cases_agreeing", std::to_string(agree) + " of " + std::to_string(cases.size()));
}

}  // namespace
}  // namespace ehs::test_io

namespace ehs::test_io {
using namespace ehs::scenario;
using namespace ehs::results;
using namespace ehs::studies;
namespace {

TEST(Axes, DoubleRodAxisTracksTheSlowSineAndChecksStable) {
  const Scenario s = load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/axes/double_rod_1khz.toml");
  ASSERT_EQ(s.true_plant.model, sim::PlantModel::TwoChamber);
  const RunOutcome o = run_scenario(s);
  ASSERT_EQ(o.result.status, sim::RunStatus::Completed) << o.result.message;
  EXPECT_LE(o.metrics.steady_peak_error_m, 50e-6);
  EXPECT_EQ(check_scenario(s).verdict, analysis::CheckVerdict::Stable);
}

}  // namespace
}  // namespace ehs::test_io

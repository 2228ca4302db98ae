// SPDX-License-Identifier: BSD-3-Clause
// Joint and derived rules on a whole scenario (ehs/scenario/scenario_rules.hpp): each case is refused
// before the run with a message naming the key, the rule and the value.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include "ehs/scenario/scenario.hpp"
#include "ehs/scenario/scenario_rules.hpp"

namespace {

using ehs::scenario::Override;

std::string paper(const std::string& name) { return std::string(EHS_SOURCE_DIR) + "/scenarios/paper/" + name + ".toml"; }

// The message of loading `name` with overrides, or "" if it loads.
std::string refusal(const std::string& name, const std::vector<Override>& o) {
  try {
    (void)ehs::scenario::load_scenario(paper(name), o);
  } catch (const ehs::scenario::ScenarioError& e) {
    return e.what();
  }
  return {};
}

// The scenario is refused with a message that contains every part.
testing::AssertionResult refused(const std::string& name, const std::vector<Override>& o,
                                 std::initializer_list<const char*> parts) {
  const std::string msg = refusal(name, o);
  if (msg.empty()) return testing::AssertionFailure() << name << " was accepted";
  for (const char* part : parts) {
    if (msg.find(part) == std::string::npos) return testing::AssertionFailure() << "'" << part << "' not in: " << msg;
  }
  return testing::AssertionSuccess() << msg;
}

TEST(ScenarioRules, EveryShippedScenarioPasses) {
  int n = 0;
  for (const auto& dir : {"scenarios/paper"}) {
    for (const auto& e : std::filesystem::directory_iterator(std::string(EHS_SOURCE_DIR) + "/" + dir)) {
      if (e.path().extension() != ".toml") continue;
      const auto s = ehs::scenario::load_scenario(e.path().string());
      EXPECT_EQ(ehs::scenario::joint_rules(s), "") << e.path();
      ++n;
    }
  }
  EXPECT_GE(n, 6);
}

TEST(ScenarioRules, SampleCountOverflowIsRefusedNamingTheKeys) {
  EXPECT_TRUE(refused("experiment_1khz", {{"axis.sample_time_s", "1e-300"}}, {"axis.sample_time_s:",
                 "must be in [1e-06, 1]", "got 1e-300"}));
  EXPECT_TRUE(refused("experiment_1khz", {{"sim.duration_s", "1e300"}}, {"axis.sample_time_s:", "sim.duration_s",
                 "sim.max_trace_rows"}));
  // Within the budget once it is raised (and the output interval is long enough).
  EXPECT_EQ(refusal("experiment_1khz", {{"sim.duration_s", "2000"}, {"sim.max_trace_rows", "2000001"}}), "");
}

TEST(ScenarioRules, TraceRowsOfAContinuousRunAreBounded) {
  EXPECT_TRUE(refused("fig1_sine", {{"sim.duration_s", "1e9"}}, {"sim.output_interval_s:", "1e+12 trace rows"}));
  EXPECT_TRUE(refused("fig1_sine", {{"sim.output_interval_s", "1e-9"}}, {"sim.output_interval_s:", "4e+09 trace rows"}));
  EXPECT_TRUE(refused("fig1_sine", {{"sim.max_trace_rows", "2000000000"}}, {"sim.max_trace_rows: must be in"}));
  EXPECT_TRUE(refused("fig1_sine", {{"sim.max_trace_rows", "0"}}, {"sim.max_trace_rows: must be in 1..100000000"}));
}

TEST(ScenarioRules, ImplausibleFrictionAndUncertaintyAreRefusedByName) {
  EXPECT_TRUE(refused("fig3_fast_sine", {{"friction.fc", "1e308"}}, {"friction.fc = 1e+308 N is implausible",
                 "plant.Ps * plant.Ap = 5774.4 N"}));
  EXPECT_TRUE(refused("fig3_fast_sine", {{"friction.fs", "1e7"}}, {"friction.fs = 10000000 N is implausible"}));
  EXPECT_TRUE(refused("fig3_fast_sine", {{"friction.fv", "1e7"}}, {"friction.fv = 10000000 N s/m is implausible"}));
  EXPECT_TRUE(refused("fig3_fast_sine", {{"friction.tanh_slope", "1e308"}}, {"friction.tanh_slope = 1e+308 s/m"}));
  EXPECT_TRUE(refused("fig3_fast_sine", {{"uncertainty.k", "5e57"}}, {"uncertainty.k: 5e+57 is implausible"}));
  EXPECT_TRUE(refused("fig3_fast_sine", {{"uncertainty.m", "-0.9999"}}, {"uncertainty.m: -0.9999 is implausible"}));
  // The bounds themselves are accepted.
  EXPECT_EQ(refusal("fig3_fast_sine", {{"friction.tanh_slope", "1e6"}, {"uncertainty.k", "999"}}), "");
}

TEST(ScenarioRules, NonFiniteCoefficientsOfTheModelAreRefused) {
  // Each value is finite and > 0, but k/m overflows.
  EXPECT_TRUE(refused("fig1_sine", {{"plant.m", "1e-300"}, {"plant.k", "1e300"}}, {"plant.k, plant.m",
                 "a1 = k/m", "inf"}));
}

TEST(ScenarioRules, LoadAtOrBeyondTheSupplyPressureIsRefused) {
  // 12 MPa * 4.812e-4 m^2 = 5774.4 N.
  EXPECT_TRUE(refused("fig1_sine", {{"load.value_N", "5800"}}, {"load.value_N", "at or beyond", "plant.Ps"}));
  EXPECT_TRUE(refused("fig1_sine", {{"load.type", "\"sine\""}, {"load.value_N", "0"}, {"load.amplitude_N", "6000"}}, {"load.value_N, load.amplitude_N"}));
  // A step after the end of the run never loads the piston.
  EXPECT_EQ(refusal("fig1_sine", {{"load.type", "\"step\""}, {"load.value_N", "6000"}, {"load.step_time_s", "10"}}),
            "");
}

TEST(ScenarioRules, ReferenceBeyondTheStrokeIsRefused) {
  EXPECT_TRUE(refused("fig1_sine", {{"reference.offset_m", "0.03"}}, {"reference.amplitude_m, reference.offset_m",
                 "|x1d| = 0.05 m", "axis.stroke_m = 0.043 m"}));
  EXPECT_TRUE(refused("fig4_step", {{"reference.amplitude_m", "-0.05"}}, {"reference.amplitude_m"}));
  // Less than a period of a slow sine: only the part that is run counts.
  EXPECT_EQ(refusal("fig1_sine", {{"reference.amplitude_m", "0.05"}, {"reference.frequency_Hz", "0.01"},
                                  {"sim.duration_s", "1"}}),
            "");
}

TEST(ScenarioRules, ReferenceBoundsOfASmoothedStep) {
  ehs::rt::ReferenceParams r;
  r.kind = ehs::rt::ReferenceKind::SmoothedStep;
  r.amplitude_m = 0.01;
  r.offset_m = 0.002;
  r.filter_bandwidth_rad_s = 30.0;
  const auto b = ehs::scenario::reference_bounds(r, 4.0);
  EXPECT_NEAR(b.max_abs_position_m, 0.012, 1e-9);
  // A w tau^3 e^-tau / 6 at tau = 3; checked against the reference's own derivative there.
  EXPECT_NEAR(b.max_abs_velocity_m_per_s, ehs::rt::Reference(r).at(3.0 / 30.0).rd, 1e-12);
}

TEST(ScenarioRules, RatedCurrentThatCannotTrackTheReferenceIsRefused) {
  // 0.02 sin(4 pi t) needs A_p 0.02 4 pi = 1.21e-4 m^3/s; 50 mA gives 2.25e-4, 20 mA 0.9e-4.
  EXPECT_TRUE(refused("experiment_1khz_fast", {{"axis.rated_current_mA", "20"}}, {"axis.rated_current_mA = 20 mA",
                 "cannot track the reference"}));
  EXPECT_TRUE(refused("experiment_1khz_fast", {{"actuator.rated_current_mA", "20"}}, {"actuator.rated_current_mA = 20 mA"}));
  EXPECT_EQ(refusal("experiment_1khz_fast", {{"axis.rated_current_mA", "30"}}), "");
}

TEST(ScenarioRules, TextSettingsAreOneLineOfPrintableText) {
  // A multi-line description containing three single quotes made the resolved scenario.toml unloadable.
  const std::string text = "[scenario]\nname = \"s\"\ndescription = \"\"\"two\nlines ''' x\"\"\"\n";
  try {
    (void)ehs::scenario::parse_scenario(text, "t.toml");
    FAIL() << "accepted";
  } catch (const ehs::scenario::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("scenario.description: must be one line of printable text (control "
                                         "character 0x0A at offset 3)"),
              std::string::npos)
        << e.what();
  }
  EXPECT_TRUE(refused("fig1_sine", {{"scenario.name", "\"a\\u0007b\""}}, {"scenario.name: must be a plain file name"}));
  EXPECT_TRUE(refused("fig1_sine", {{"scenario.description", "\"a\\u0007b\""}}, {"scenario.description: must be one line"}));
  EXPECT_EQ(refusal("fig1_sine", {{"scenario.description", "\"it's \\\"quoted\\\" and 'single'\""}}), "");
}

TEST(ScenarioRules, SampleTimeLongerThanTheRunIsRefused) {
  EXPECT_TRUE(refused("experiment_1khz", {{"axis.sample_time_s", "5"}}, {"axis.sample_time_s",
                 "<= sim.duration_s"}));
}

TEST(ScenarioRules, BudgetKeysAreValidatedAndRoundTrip) {
  EXPECT_TRUE(refused("fig1_sine", {{"sim.max_steps_per_s", "0"}}, {"sim.max_steps_per_s: must be finite and > 0"}));
  EXPECT_TRUE(refused("fig1_sine", {{"sim.max_wall_time_s", "nan"}}, {"sim.max_wall_time_s"}));
  const auto s = ehs::scenario::load_scenario(paper("fig1_sine"), {{"sim.max_steps_per_s", "5e5"},
                                                             {"sim.max_wall_time_s", "inf"},
                                                             {"sim.max_trace_rows", "5000"}});
  const auto again = ehs::scenario::parse_scenario(ehs::scenario::to_toml(s), "resolved");
  EXPECT_EQ(again.sim.run.max_steps_per_s, 5e5);
  EXPECT_TRUE(std::isinf(again.sim.run.max_wall_time_s));
  EXPECT_EQ(again.sim.run.max_trace_rows, 5000);
  EXPECT_EQ(ehs::scenario::sampled_spec(again).integration.max_steps_per_s, 5e5);
  EXPECT_EQ(ehs::scenario::sampled_spec(again).max_trace_rows, 5000);
}

}  // namespace

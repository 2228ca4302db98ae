// SPDX-License-Identifier: BSD-3-Clause
// Scenario schema: loader, --set overrides, resolved output, and that every rule names its key.
#include <gtest/gtest.h>

#include <cmath>

#include "ehs/results/output.hpp"
#include "ehs/studies/runner.hpp"
#include "ehs/scenario/scenario.hpp"

using namespace ehs::scenario;
using namespace ehs::results;
using namespace ehs::studies;
namespace rt = ehs::rt;

namespace {
std::string paper(const std::string& name) { return std::string(EHS_SOURCE_DIR) + "/scenarios/paper/" + name + ".toml"; }

std::string error_of(const std::string& toml, const std::vector<Override>& o = {}) {
  try {
    (void)parse_scenario(toml, "test.toml", o);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Scenario, PaperFilesLoadWithNotesItem5Pattern) {
  const Scenario s = load_scenario(paper("fig1_sine"));
  EXPECT_EQ(s.name, "fig1_sine");
  EXPECT_DOUBLE_EQ(s.uncertainty.rel.m_kg, 0.2);
  EXPECT_DOUBLE_EQ(s.uncertainty.rel.Cd, -0.2);
  EXPECT_DOUBLE_EQ(s.uncertainty.rel.Ps_Pa, 0.0);
  EXPECT_DOUBLE_EQ(s.uncertainty.apply(s.plant).Vt_m3, 6.2e-5 * 1.2);
  EXPECT_FALSE(s.observer.use_gains);
  EXPECT_DOUBLE_EQ(s.load.value_N, 1000.0);
  EXPECT_DOUBLE_EQ(s.controller.gains.k3, 350.0);
  EXPECT_DOUBLE_EQ(s.controller.gains.k4, 1.0);
  // Every paper scenario spells out the same pattern as the library's paper_uncertainty_pattern().
  const auto pattern = ehs::sim::paper_uncertainty_pattern();
  for (const char* name : {"fig1_sine", "fig3_fast_sine", "fig4_step", "experiment_1khz", "experiment_1khz_fast",
                           "table2"}) {
    const Scenario p = load_scenario(paper(name));
    std::vector<double> got, want;
    ehs::param::for_each_number(const_cast<Scenario&>(p).uncertainty.rel,
                                [&](const ehs::param::Info&, double& x) { got.push_back(x); });
    auto pat = pattern;
    ehs::param::for_each_number(pat.rel, [&](const ehs::param::Info&, double& x) { want.push_back(x); });
    EXPECT_EQ(got, want) << name;
    EXPECT_DOUBLE_EQ(p.load.value_N, 1000.0) << name;
  }
}

TEST(Scenario, ResolvedTomlRoundTripsExactly) {
  for (const char* name : {"experiment_1khz", "experiment_1khz_fast", "table2"}) {  // sampled
    const Scenario a = load_scenario(paper(name), {{"sim.seed", "12"}, {"pid.anti_windup", "conditional"}});
    const std::string text = to_toml(a);
    const Scenario b = parse_scenario(text, "resolved");
    EXPECT_EQ(to_toml(b), text) << name;
    EXPECT_EQ(b.sim.seed, 12);
    EXPECT_EQ(b.pid.anti_windup, ehs::rt::AntiWindup::ConditionalIntegration);
    EXPECT_EQ(b.compare.controllers, a.compare.controllers);
  }
  for (const char* name : {"fig1_sine", "fig3_fast_sine", "fig4_step"}) {
    const Scenario a = load_scenario(paper(name), {{"observer.l1", "2100"}, {"controller.k4", "0.5"}});
    const std::string text = to_toml(a);
    const Scenario b = parse_scenario(text, "resolved");
    EXPECT_EQ(to_toml(b), text) << name;
    EXPECT_TRUE(b.observer.use_gains);
    EXPECT_DOUBLE_EQ(b.observer.gains.l[0], 2100.0);
    EXPECT_DOUBLE_EQ(b.controller.gains.k4, 0.5);
  }
}

TEST(Scenario, IntegersAreAcceptedForRealKeys) {
  const Scenario s = parse_scenario("[plant]\nm = 12\n", "t");
  EXPECT_DOUBLE_EQ(s.plant.m_kg, 12.0);
}

TEST(Scenario, OverrideBeatsFileAndSwitchesObserverDesign) {
  const std::string file = "[observer]\nbandwidth_rad_s = 3000\n";
  EXPECT_EQ(parse_scenario(file, "t").observer.resolved().l[0], ehs::rt::HgesoGains::from_bandwidth(3000).l[0]);
  const Scenario s = parse_scenario(file, "t", {{"observer.l1", "1000"}});
  EXPECT_TRUE(s.observer.use_gains);
  EXPECT_NE(error_of("[observer]\nbandwidth_rad_s = 3000\nl1 = 5\n").find("two ways"), std::string::npos);
  EXPECT_NE(error_of("", {{"observer.l1", "5"}, {"observer.bandwidth_rad_s", "10"}}).find("two ways"),
            std::string::npos);
}

TEST(Scenario, UnknownKeysSuggestTheNearest) {
  EXPECT_NE(error_of("[controller]\nk5 = 1\n").find("did you mean 'controller.k"), std::string::npos);
  EXPECT_NE(error_of("[sim]\nduration = 1\n").find("did you mean 'sim.duration_s'"), std::string::npos);
  EXPECT_NE(error_of("", {{"frction.fv", "1"}}).find("did you mean 'friction.fv'"), std::string::npos);
  EXPECT_NE(error_of("[plant]\nm = [1, 2]\n").find("not an array"), std::string::npos);
  EXPECT_NE(error_of("[plant]\nm = \"heavy\"\n").find("plant.m: must be a number"), std::string::npos);
  EXPECT_NE(error_of("[plant]\nm = true\n").find("plant.m: must be a number"), std::string::npos);
  EXPECT_NE(error_of("[load]\ntype = 3\n").find("load.type: must be a string"), std::string::npos);
  EXPECT_NE(error_of("[scenario]\nname = \"a b\"\n").find("scenario.name"), std::string::npos);
  EXPECT_NE(error_of("[plant\n").find("test.toml:"), std::string::npos);
  EXPECT_THROW((void)parse_override("controller.k4"), ScenarioError);
  EXPECT_EQ(parse_override("reference.type=step").value, "step");
}

// Every numeric key, set to NaN, is refused with a message that names that very key.
TEST(Scenario, EveryNumericRuleNamesItsKey) {
  int checked = 0;
  for (const auto& k : scenario_keys()) {
    if (k.unit == "-" && k.rule.rfind("one of", 0) == 0) continue;  // choices
    if (k.rule == "any text") continue;
    if (k.rule.find("NaN = ") != std::string::npos) continue;  // NaN is a value of its own ("derived")
    const std::string msg = error_of("", {{k.key, "nan"}});
    EXPECT_NE(msg.find(k.key), std::string::npos) << k.key << " -> '" << msg << "'";
    ++checked;
  }
  EXPECT_GT(checked, 50);
}

TEST(Scenario, DerivedPlantMustStayValid) {
  // uncertainty.Vt = -1 would make the true volume zero.
  EXPECT_NE(error_of("[uncertainty]\nVt = -1\n").find("uncertainty.Vt"), std::string::npos);
}

TEST(Output, JsonAndCsvAreWellFormed) {
  ehs::sim::TraceRow r;
  r.t = 0.5;
  r.x1 = 1e-3;
  const std::string csv = trace_csv({r});
  EXPECT_EQ(csv.substr(0, 8), "t,x1d,x1");
  EXPECT_NE(csv.find("\n0.5,0,0.001,"), std::string::npos);
  JsonObject j;
  j.numbers = {{"a", 1.5}, {"inf", INFINITY}};
  j.strings = {{"s", "x\"y"}};
  const std::string js = j.dump();
  EXPECT_NE(js.find("\"a\": 1.5"), std::string::npos);
  EXPECT_EQ(js.find("inf"), std::string::npos);
  EXPECT_NE(js.find("x\\\"y"), std::string::npos);
}

// Sampled mode: the continuous gains l1..l4 do not apply, and baselines need a sampled loop.
TEST(Scenario, SampledModeRules) {
  EXPECT_NE(error_of("[sim]\nmode = \"sampled\"\n[observer]\nl1 = 5\nl2 = 5\nl3 = 5\nl4 = 5\nepsilon = 0.01\n")
                .find("in sim.mode = \"sampled\" the discrete observer is designed from observer.bandwidth_rad_s"),
            std::string::npos);
  EXPECT_NE(error_of("", {{"controller.type", "pid"}}).find("only \"proposed\" runs in sim.mode = \"continuous\""),
            std::string::npos);
  EXPECT_NE(error_of("", {{"sim.mode", "sampled"}, {"sim.duration_s", "0.2"}, {"axis.sample_time_s", "0.5"}}).find("axis.sample_time_s: must be <= sim.duration_s (got 0.5 > 0.2)"),
            std::string::npos);
  EXPECT_NE(error_of("", {{"controller.sample_time_s", "1e-3"}}).find("'controller.sample_time_s' was renamed to 'axis.sample_time_s'"),
            std::string::npos);
  EXPECT_NE(error_of("", {{"sim.mode", "sampled"}, {"controller.kappa", "2"}}).find("controller.kappa: must be in (0, 1]"),
            std::string::npos);
  EXPECT_EQ(error_of("", {{"sim.mode", "sampled"}}), "");
}

// controller.type picks the controller; the variants change exactly what docs/baselines.md says.
TEST(Scenario, MakeControllerForEveryType) {
  Scenario s = parse_scenario("[sim]\nmode = \"sampled\"\nduration_s = 1.0\n", "test.toml", {});
  s.axis.sample_time_s = 2e-3;
  s.sim.run.output_interval_s = 4e-3;  // a whole multiple of Ts, as sampled mode requires
  s.controller.type = "proposed";
  EXPECT_NE(dynamic_cast<rt::HgesoBacksteppingController*>(make_controller(s).get()), nullptr);
  s.controller.type = "pid";
  auto pid = make_controller(s);
  EXPECT_NE(dynamic_cast<rt::PidController*>(pid.get()), nullptr);
  EXPECT_DOUBLE_EQ(pid->sample_time_s(), 2e-3);
  EXPECT_DOUBLE_EQ(pid_params(s).axis.rated_current_mA, s.axis.rated_current_mA);
  s.controller.type = "ladrc";
  EXPECT_NE(dynamic_cast<rt::LadrcController*>(make_controller(s).get()), nullptr);
  s.controller.type = "backstepping";
  EXPECT_NE(dynamic_cast<rt::ConventionalBackstepping*>(make_controller(s).get()), nullptr);
  EXPECT_DOUBLE_EQ(backstepping_params(s).gains.k2b, 6000.0);  // printed
  EXPECT_DOUBLE_EQ(backstepping_params(s).velocity_filter_rad_s, 0.0);
  const auto v1k = rt::sampled_1khz_variant(backstepping_params(s));
  EXPECT_DOUBLE_EQ(v1k.gains.k2b, 1500.0);
  EXPECT_DOUBLE_EQ(v1k.velocity_filter_rad_s, 300.0);
  EXPECT_DOUBLE_EQ(v1k.gains.k0b, 10.0);
  const auto tuned = rt::tuned_1khz_variant(backstepping_params(s));
  EXPECT_DOUBLE_EQ(tuned.gains.k0b, 1e5);
  EXPECT_DOUBLE_EQ(tuned.gains.k1b, 1300.0);
  // Every registry row builds its controller.
  for (const auto& row : controllers()) {
    s.controller.type = std::string(row.name);
    EXPECT_NE(make_controller(s), nullptr) << row.name;
    EXPECT_EQ(&controller(row.name), &row);
  }
  EXPECT_THROW((void)controller("lqr"), ScenarioError);
  EXPECT_EQ(default_comparison(), "proposed,backstepping,pid,ladrc");
  EXPECT_EQ(parse_controller_list(" pid , ladrc").size(), 2u);
  EXPECT_THROW((void)parse_controller_list(""), ScenarioError);
  EXPECT_NE(error_of("[compare]\ncontrollers = \"pid\"\n").find("compare.controllers: a comparison needs sim.mode"),
            std::string::npos);
  EXPECT_NE(error_of("[sim]\nmode = \"sampled\"\n[compare]\ncontrollers = \"pid,x\"\n").find("compare.controllers: unknown"),
            std::string::npos);
}

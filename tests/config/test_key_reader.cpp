// SPDX-License-Identifier: BSD-3-Clause
// The one reader of described keys (ehs/config/key_reader.hpp), for both doors: the same
// conversions and messages, the scenario's prefixed by the file name; what differs is a parameter
// (skipped sections, known names, renamed keys).
#ifdef EHS_HAVE_IO
#include <gtest/gtest.h>

#include <cstdint>
#include <string>

#include "ehs/config/controller_config.hpp"
#include "ehs/config/key_reader.hpp"
#include "ehs/model/plant_params.hpp"
#include "ehs/scenario/scenario.hpp"

namespace {

using namespace ehs;

std::string config_error(const std::string& text) {
  try {
    (void)config::parse_toml(text);
  } catch (const config::ConfigError& e) {
    return e.what();
  }
  return "accepted";
}
std::string scenario_error(const std::string& text, const std::vector<scenario::Override>& sets = {}) {
  try {
    (void)scenario::parse_scenario(text, "f.toml", sets);
  } catch (const scenario::ScenarioError& e) {
    return e.what();
  }
  return "accepted";
}

TEST(KeyReader, BothDoorsGiveOneMessageTheScenarioLocatesIt) {
  for (const std::string text : {"[plant]\nm = \"heavy\"\n", "[pid]\nanti_windup = \"sometimes\"\n",
                                 "[ladrc]\norder = 2.5\n", "[ladrc]\nreference_feedforward = 1\n",
                                 "[plnat]\nm = 1.0\n", "[plant]\nmm = 1.0\n",
                                 "[plant]\nm = [1.0]\n", "[observer]\nbandwidth_rad_s = 100.0\nl1 = 1.0\n"}) {
    SCOPED_TRACE(text);
    const std::string c = config_error(text);
    ASSERT_NE(c, "accepted");
    EXPECT_EQ(scenario_error(text), "f.toml: " + c);
  }
  EXPECT_EQ(config_error("[plant]\nm = \"heavy\"\n"),
            "plant.m: must be a number in kg (finite and > 0) (got 'heavy')");
}

TEST(KeyReader, AKeyWrittenAsATableIsRefusedOnBothDoors) {
  EXPECT_EQ(config_error("[plant.m]\nx = 1\n"), "plant.m: must be a single value, not a table");
  EXPECT_EQ(scenario_error("[plant]\nm = {}\n"), "f.toml: plant.m: must be a single value, not a table");
}

TEST(KeyReader, AnIntegerIsANumberOnlyWhereADoubleHoldsItExactly) {
  model::PlantParams p;
  constexpr std::int64_t kWhole = std::int64_t{1} << 53;
  config::GivenValues given{{"m", config::given_value(kWhole, "")}};
  (void)config::assign_values(p, given);
  EXPECT_EQ(p.m_kg, 9007199254740992.0);
  given = {{"m", config::given_value(kWhole + 1, "x.toml")}};
  try {
    (void)config::assign_values(p, given);
    ADD_FAILURE() << "accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "x.toml: m: must be a number in kg (finite and > 0) (got 9007199254740993)");
  }
}

TEST(KeyReader, WhatTheDoorsDifferInIsAParameter) {
  // Skipped sections: the library skips the simulation's, the scenario loader the foreign tables.
  EXPECT_EQ(config_error("[sim]\nmode = 1\n[uncertainty]\nno_such = 2\n"), "accepted");
  EXPECT_EQ(scenario_error("[montecarlo]\nanything = [1, 2]\n"), "accepted");
  const config::Leaves l = config::read_toml("[a]\nx = 1\n[b]\ny = \"s\"\n", "t", [](std::string_view s) {
    return s == "a";
  }, "W");
  ASSERT_EQ(l.values.size(), 1u);
  EXPECT_EQ(l.values.at("b.y").shown, "'s'");  // as toml++ writes a string
  EXPECT_EQ(l.values.at("b.y").where, "W");
  EXPECT_EQ(l.tables, std::vector<std::string>{"b"});
  // The scenario's renamed keys (the library has none).
  EXPECT_EQ(scenario_error("[controller]\nsample_time_s = 0.001\n"),
            "f.toml: key 'controller.sample_time_s' was renamed to 'axis.sample_time_s'");
  EXPECT_NE(config_error("[controller]\nsample_time_s = 0.001\n").find("unknown key 'controller.sample_time_s'"),
            std::string::npos);
  // --set: located at --set, and it decides the observer design again.
  EXPECT_EQ(scenario_error("", {{"plant.m", "true"}}), "--set: plant.m: must be a number in kg (finite and > 0) (got true)");
  const auto s = scenario::parse_scenario("[observer]\nl1 = 4.0\nl2 = 6.0\nl3 = 4.0\nl4 = 1.0\n", "f.toml",
                                          {{"observer.bandwidth_rad_s", "3000"}});
  EXPECT_FALSE(s.observer.use_gains);
}

}  // namespace
#endif

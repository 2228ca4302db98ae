// SPDX-License-Identifier: BSD-3-Clause
// Input limits before parsing (ehs/scenario/toml_limits.hpp) and `--set` values as one TOML value.
#include <gtest/gtest.h>

#include <string>

#include "ehs/scenario/scenario.hpp"
#include "ehs/scenario/toml_limits.hpp"

namespace {

using ehs::scenario::OverrideValue;
using ehs::scenario::ScenarioError;

std::string repeat(const std::string& s, int n) {
  std::string out;
  for (int i = 0; i < n; ++i) out += s;
  return out;
}

std::string load_error(const std::string& text, const std::vector<ehs::scenario::Override>& o = {}) {
  try {
    (void)ehs::scenario::parse_scenario(text, "t.toml", o);
  } catch (const ScenarioError& e) {
    return e.what();
  }
  return {};
}

TEST(TomlLimits, DepthCountsHeadersDottedKeysArraysAndInlineTables) {
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("[sensors.position]\nadc_bits = 12\n"), 3);
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("a.b.c.d = 1\n"), 4);
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("[a]\nb.c = [[1], {d.e = 2}]\n"), 7);  // a.b.c + [ + { + d.e
  // After an array of tables, each component may hide one more level (toml++ builds 2 for [[s]]).
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("[[a.b]]\nc = 1\n"), 6);
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("[[s]]\n"), 2);
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("x.y = 1\n[[s]]\n"), 2);
  // Dots and brackets inside strings, quoted keys and comments are not levels.
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("\"a.b.c\" = 'x.y[z'  # [q.r.s.t]\n"), 1);
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("a = \"\"\"\n[x.y.z.w]\n\"\"\"\nb = '''[[[['''\n"), 1);
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("a = \"esc \\\" [x.y]\"\n"), 1);
  // A byte order mark does not hide the first line.
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("\xEF\xBB\xBF[a.b.c.d.e]\n"), 5);
  // Numbers with dots are not levels either.
  EXPECT_EQ(ehs::scenario::toml_nesting_depth("x = 1.5e3\ny = [1.0, 2.5]\n"), 2);
}

TEST(TomlLimits, DeepTableHeaderIsRefusedBeforeParsing) {
  // About 100 KB; toml++ overflows its stack on this (the reason for the limit).
  const std::string header = "[" + repeat("a.", 50000) + "a]\n";
  const std::string e = load_error(header);
  EXPECT_NE(e.find("t.toml:1: nesting deeper than 16 levels"), std::string::npos) << e;
  const std::string dotted = "x = 1\n" + repeat("a.", 50000) + "a = 1\n";
  const std::string e2 = load_error(dotted);
  EXPECT_NE(e2.find("t.toml:2: nesting deeper"), std::string::npos) << e2;
  // No leaf at all: still refused (it used to run the defaults).
  EXPECT_NE(load_error("[" + repeat("a.", 20000) + "a]").find("nesting deeper"), std::string::npos);
  // Deep arrays and inline tables.
  EXPECT_NE(load_error("v = " + repeat("[", 5000) + repeat("]", 5000)).find("nesting deeper"), std::string::npos);
  EXPECT_NE(load_error("v = " + repeat("{a = ", 5000) + "1" + repeat("}", 5000)).find("nesting deeper"),
            std::string::npos);
}

TEST(TomlLimits, DepthAtTheLimitIsLeftToTheParser) {
  // 16 levels pass the scanner; the loader then refuses the unknown section by name.
  const std::string e = load_error(repeat("a.", 15) + "a = 1\n");
  EXPECT_EQ(e.find("nesting"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown section [a]"), std::string::npos) << e;
}

TEST(TomlLimits, OversizedTextIsRefused) {
  const std::string big = "# " + std::string(ehs::scenario::kMaxTomlBytes, 'x') + "\n";
  const std::string e = load_error(big);
  EXPECT_NE(e.find("more than the limit of 1048576 bytes"), std::string::npos) << e;
}

TEST(TomlLimits, ShippedScenariosPassTheScanner) {
  for (const char* f : {"scenarios/paper/fig1_sine.toml", "scenarios/paper/table2.toml",
                        "scenarios/paper/experiment_1khz.toml"}) {
    EXPECT_NO_THROW((void)ehs::scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/" + f)) << f;
  }
}

TEST(OverrideValue, ParsesExactlyOneValue) {
  auto v = ehs::scenario::parse_override_value("controller.k4", "0");
  EXPECT_EQ(v.kind, OverrideValue::Kind::Integer);
  v = ehs::scenario::parse_override_value("controller.k4", "1.5e3  # comment");
  EXPECT_EQ(v.kind, OverrideValue::Kind::Real);
  EXPECT_EQ(std::get<double>(v.value), 1500.0);
  v = ehs::scenario::parse_override_value("sim.computation_delay", "true");
  EXPECT_EQ(v.kind, OverrideValue::Kind::Boolean);
  v = ehs::scenario::parse_override_value("scenario.name", "\"quoted\"");
  EXPECT_EQ(v.kind, OverrideValue::Kind::String);
  EXPECT_EQ(std::get<std::string>(v.value), "quoted");
  v = ehs::scenario::parse_override_value("scenario.name", "bare words");
  EXPECT_EQ(v.kind, OverrideValue::Kind::Raw);
  EXPECT_EQ(std::get<std::string>(v.value), "bare words");
  v = ehs::scenario::parse_override_value("scenario.name", "2024-01-02");  // a date is its text
  EXPECT_EQ(v.kind, OverrideValue::Kind::Raw);
}

TEST(OverrideValue, RefusesNewlinesArraysTablesDepthAndSize) {
  auto msg = [](const std::string& value) {
    try {
      (void)ehs::scenario::parse_override_value("controller.k4", value);
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(msg("1\n[a]\nb = 2").find("--set controller.k4: the value must be one line"), std::string::npos);
  EXPECT_NE(msg("1\r").find("one line"), std::string::npos);
  EXPECT_NE(msg("[1, 2]").find("not an array"), std::string::npos);
  EXPECT_NE(msg("{a = 1}").find("not an inline table"), std::string::npos);
  EXPECT_NE(msg(repeat("[", 100) + repeat("]", 100)).find("nests deeper"), std::string::npos);
  EXPECT_NE(msg(std::string(5000, '1')).find("more than the limit of 4096 bytes"), std::string::npos);
  // Not UTF-8: a TOML file cannot hold it, so the resolved scenario would not reproduce it.
  EXPECT_NE(msg("a\xff\xff" "b").find("not valid UTF-8 (byte 0xFF at offset 1)"), std::string::npos);
  EXPECT_NE(msg("\xc0\xaf").find("not valid UTF-8"), std::string::npos);      // overlong '/'
  EXPECT_NE(msg("\xed\xa0\x80").find("not valid UTF-8"), std::string::npos);  // a surrogate
  EXPECT_NE(msg("\xe2\x82").find("not valid UTF-8"), std::string::npos);      // truncated
  EXPECT_EQ(msg("\"caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80\""), "");     // well-formed

}

TEST(OverrideValue, SetWithATableHeaderIsRefusedByTheLoader) {
  const std::string text = "[sim]\nduration_s = 1.0\n";
  const std::string e = load_error(text, {{"controller.k4", "1\n[plant]\nm = 1e-300"}});
  EXPECT_NE(e.find("--set controller.k4: the value must be one line"), std::string::npos) << e;
  // A text key still takes non-TOML text as the string, and TOML strings unquoted.
  const auto s = ehs::scenario::parse_scenario(text, "t.toml", {{"scenario.name", "my_run"}});
  EXPECT_EQ(s.name, "my_run");
  const auto q = ehs::scenario::parse_scenario(text, "t.toml", {{"scenario.description", "\"a b\""}});
  EXPECT_EQ(q.description, "a b");
  EXPECT_NE(load_error(text, {{"controller.k4", "fast"}}).find("is not a number"), std::string::npos);
}

}  // namespace

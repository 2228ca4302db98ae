// SPDX-License-Identifier: BSD-3-Clause
#include <array>
// The configuration library (ehs/config): the same keys, rules and messages as the scenario
// loader, and the same controllers as ehs::scenario::make_controller.
#ifdef EHS_HAVE_IO
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <set>
#include <sstream>

#include "ehs/config/c_params.hpp"
#include "ehs/config/controller_config.hpp"
#include "ehs/config/controller_rows.hpp"
#include "ehs/config/ehs_config.h"
#include "ehs/scenario/controllers.hpp"
#include "ehs/scenario/scenario.hpp"

namespace {

using namespace ehs;

std::string read_text(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}
const std::string kScenario = std::string(EHS_SOURCE_DIR) + "/scenarios/paper/experiment_1khz.toml";

std::string with(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A closed-loop-like input sequence: position and pressure from smooth signals, a few repeats.
std::vector<rt::AxisInput> inputs(double ts, int n) {
  std::vector<rt::AxisInput> v;
  for (int k = 0; k < n; ++k) {
    rt::AxisInput in;
    in.time_s = k * ts;
    in.position_m = 0.018 * std::sin(3.0 * in.time_s) + 1e-5 * std::sin(0.37 * k);
    in.load_pressure_Pa = 2.0e6 * std::cos(2.0 * in.time_s);
    v.push_back(in);
  }
  return v;
}

// The first sample at which the two controllers' outputs differ in any bit; -1 if none.
int first_difference(rt::AxisController& a, ehs_rt_controller* b, double ts) {
  rt::AxisOutput oa;
  int k = 0;
  int nonzero = 0;
  for (const auto& in : inputs(ts, 3000)) {
    const rt::Status sa = a.step(in, oa);
    ehs_rt_input ci;
    ehs_rt_default_input(&ci);
    ci.time_s = in.time_s;
    ci.position_m = in.position_m;
    ci.load_pressure_Pa = in.load_pressure_Pa;
    ehs_rt_output ob;
    ob.struct_size = sizeof ob;
    const ehs_rt_status sb = ehs_rt_step(b, &ci, &ob);
    if (static_cast<int>(sa) != static_cast<int>(sb) ||
        std::memcmp(&oa.current_mA, &ob.current_mA, sizeof(double)) != 0 ||
        std::memcmp(&oa.reference_m, &ob.reference_m, sizeof(double)) != 0) {
      return k;
    }
    nonzero += oa.current_mA != 0.0;
    ++k;
  }
  EXPECT_GT(nonzero, 2000);  // the comparison is of real commands
  return -1;
}
void expect_same_steps(rt::AxisController& a, ehs_rt_controller* b, double ts) {
  EXPECT_EQ(first_difference(a, b, ts), -1);
}

struct KeyRow {
  std::string unit, rule;
};
std::map<std::string, KeyRow> scenario_key_rows() {
  std::map<std::string, KeyRow> m;
  for (const auto& k : scenario::scenario_keys()) m[k.key] = {k.unit, k.rule};
  return m;
}

TEST(Config, KeysUnitsAndRulesAreTheScenarios) {
  const auto rows = scenario_key_rows();
  const config::ControllerConfig c;
  config::ControllerConfig with_gains;
  with_gains.observer.use_gains = true;
  std::set<std::string> seen;
  for (const config::ControllerConfig* cfg : {&c, static_cast<const config::ControllerConfig*>(&with_gains)}) {
    for (const auto& k : config::keys(*cfg)) {
      seen.insert(k.key);
      const auto it = rows.find(k.key);
      ASSERT_NE(it, rows.end()) << k.key << " is not a scenario key";
      EXPECT_EQ(it->second.unit, k.unit) << k.key;
      // controller.type: the scenario's rule lists every registry row, this one the rt
      // controllers of the C ABI (ControllerTypesAreTheRegistrys).
      if (k.key != "controller.type") EXPECT_EQ(it->second.rule, k.rule) << k.key;
    }
  }
  // Every scenario key of a controller section is a configuration key.
  for (const auto& [key, row] : rows) {
    const std::string section = key.substr(0, key.find('.'));
    const bool simulation = std::find(config::kSimulationSections.begin(), config::kSimulationSections.end(),
                                      section) != config::kSimulationSections.end();
    // Registry controllers without a C ABI struct have their own section in the scenario only.
    const bool sim_only = std::find(config::kSimulationOnlySections.begin(), config::kSimulationOnlySections.end(),
                                    section) != config::kSimulationOnlySections.end();
    if (!simulation && !sim_only) {
      EXPECT_TRUE(seen.count(key)) << key << " is missing from the configuration";
    }
  }
}

TEST(Config, SkipsEverySectionTheScenarioLoaderSkips) {
  for (const char* f : scenario::kForeignSections) {
    EXPECT_NE(std::find(config::kSimulationSections.begin(), config::kSimulationSections.end(), f),
              config::kSimulationSections.end())
        << f;
  }
  // A scenario's simulation sections, and only those, are skipped.
  std::set<std::string> top;
  for (const auto& k : scenario::scenario_keys()) top.insert(k.key.substr(0, k.key.find('.')));
  for (const std::string_view s : config::kSimulationSections) {
    const bool foreign = std::find_if(std::begin(scenario::kForeignSections), std::end(scenario::kForeignSections),
                                      [&](const char* f) { return s == f; }) != std::end(scenario::kForeignSections);
    EXPECT_TRUE(top.count(std::string(s)) || foreign) << s << " is not a scenario section";
  }
  EXPECT_EQ(config::parse_toml("[montecarlo]\nruns = 3\n[sim]\nmode = 1\n[controller]\ntype = \"pid\"\n").controller.type,
            "pid");
  EXPECT_THROW((void)config::parse_toml("[simm]\nmode = 1\n"), config::ConfigError);
}

TEST(Config, ControllerTypesAreTheRegistrys) {
  // The configuration's types are the registry's rows that have a C ABI struct, in registry
  // order; every other row is refused as controller.type, and its own section is skipped.
  std::set<std::string> config_sections;
  for (const auto& k : config::keys(config::ControllerConfig{})) config_sections.insert(k.key.substr(0, k.key.find('.')));
  std::vector<std::string_view> created;
  for (const auto& row : scenario::controllers()) {
    SCOPED_TRACE(std::string(row.name));
    const std::string type = "[controller]\ntype = \"" + std::string(row.name) + "\"\n";
    const auto c = std::find(config::kControllerTypes.begin(), config::kControllerTypes.end(), row.name);
    if (c != config::kControllerTypes.end()) {
      created.push_back(row.name);
      EXPECT_EQ(config::parse_toml(type).controller.type, row.name);
      continue;
    }
    EXPECT_THROW((void)config::parse_toml(type), config::ConfigError);
    // Its sections that the configuration does not have are skipped, whatever they hold.
    std::stringstream ss{std::string(row.sections)};
    for (std::string s; std::getline(ss >> std::ws, s, ',');) {
      if (config_sections.count(s) > 0) continue;
      EXPECT_NE(std::find(config::kSimulationOnlySections.begin(), config::kSimulationOnlySections.end(), s),
                config::kSimulationOnlySections.end())
          << s;
      EXPECT_EQ(config::parse_toml("[" + s + "]\nno_such_key = 1\n").controller.type, "proposed");
    }
  }
  EXPECT_EQ(created, std::vector<std::string_view>(config::kControllerTypes.begin(), config::kControllerTypes.end()));
  // A typo of a section is refused with the nearest name, not skipped.
  try {
    (void)config::parse_toml("[plnat]\nm = 1.0\n");
    ADD_FAILURE() << "accepted";
  } catch (const config::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("did you mean [plant]"), std::string::npos) << e.what();
  }
}

TEST(Config, Experiment1kHzStepsBitIdenticallyToTheScenarioController) {
  const std::string text = read_text(kScenario);
  const auto expected = scenario::make_controller(scenario::parse_scenario(text, kScenario));
  ehs_rt_controller* c = nullptr;
  char err[512];
  ASSERT_EQ(ehs_config_create_from_toml(text.c_str(), &c, err, sizeof err), EHS_RT_OK) << err;
  expect_same_steps(*expected, c, 1e-3);
  ehs_rt_destroy(c);
  // The comparison sees a change of one gain in its last digit.
  const std::string other = with(text, "k1 = 300.0", "k1 = 300.00000000000006");
  ASSERT_EQ(ehs_config_create_from_toml(other.c_str(), &c, err, sizeof err), EHS_RT_OK) << err;
  const auto again = scenario::make_controller(scenario::parse_scenario(text, kScenario));
  EXPECT_NE(first_difference(*again, c, 1e-3), -1);
  ehs_rt_destroy(c);
}

TEST(Config, EveryControllerTypeStepsLikeTheScenarios) {
  // Non-default settings in the sections of the rows' own (p_vff's): the configuration reads them.
  const std::string base = read_text(kScenario) + "\n[backstepping]\npressure = \"observer\"\n" +
                           "\n[p_vff]\nkp_1_s = 150.0\nvelocity_feedforward = 0.8\n";
  for (const std::string_view type : config::kControllerTypes) {
    SCOPED_TRACE(std::string(type));
    const std::string text = with(base, "type = \"proposed\"", "type = \"" + std::string(type) + "\"");
    const auto expected = scenario::make_controller(scenario::parse_scenario(text, "t.toml"));
    ehs_rt_controller* c = nullptr;
    char err[512];
    ASSERT_EQ(ehs_config_create_from_toml(text.c_str(), &c, err, sizeof err), EHS_RT_OK) << err;
    expect_same_steps(*expected, c, 1e-3);
    ehs_rt_destroy(c);
  }
}

// The message of `ehs run` (io's loader) without its "FILE: " prefix.
std::string io_message(const std::string& text) {
  try {
    (void)scenario::parse_scenario(text, "f.toml");
  } catch (const scenario::ScenarioError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("f.toml: ", 0), 0u) << m;
    return m.substr(std::strlen("f.toml: "));
  }
  ADD_FAILURE() << "accepted";
  return {};
}
std::string config_message(const std::string& text) {
  ehs_rt_controller* c = reinterpret_cast<ehs_rt_controller*>(1);
  char err[512] = "unset";
  EXPECT_EQ(ehs_config_create_from_toml(text.c_str(), &c, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_EQ(c, nullptr);
  return err;
}

TEST(Config, BadValuesGiveTheMessagesOfEhsRun) {
  const std::string text = read_text(kScenario);
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"m = 10.0", "m = -1.0"},
           {"m = 10.0", "m = \"a\""},
           {"kappa = 0.5 ", "kappa = 2.0 "},
           {"sample_time_s = 0.001 ", "sample_time_s = 0 "},
           {"[observer]", "[observer]\nl1 = 3.0\n"},
           {"k1 = 300.0", "k1 = 300.0\nk9 = 1.0"},
       }) {
    SCOPED_TRACE(to);
    const std::string bad = with(text, from, to);
    const std::string expected = io_message(bad);
    EXPECT_EQ(config_message(bad), expected);
    EXPECT_FALSE(expected.empty());
  }
  EXPECT_EQ(config_message(with(text, "m = 10.0", "m = -1.0")), "plant.m: must be finite and > 0 (got -1)");
  // controller.type: the same message, listing the types this library creates (the scenario's
  // registry also has those without a C ABI struct, config/controller_rows.hpp).
  EXPECT_EQ(config_message(with(text, "type = \"proposed\"", "type = \"propsed\"")),
            "controller.type: \"propsed\" is not allowed; one of: proposed, backstepping, backstepping_1khz, "
            "backstepping_tuned, pid, ladrc, p_vff (did you mean \"proposed\"?)");
}

TEST(Config, JsonIsTheSameKeys) {
  const std::string toml = "[controller]\ntype = \"pid\"\n[pid]\nkp = 2000.0\nki = 10\n[axis]\nsample_time_s = 0.0005\n";
  const std::string json = R"({"controller": {"type": "pid"}, "pid": {"kp": 2000.0, "ki": 10},
                               "axis": {"sample_time_s": 0.0005}, "units": {"pid.kp": "mA/m"}})";
  const auto a = config::parse_toml(toml);
  const auto b = config::parse_json(json);
  const auto pa = std::get<rt::PidControllerParams>(config::controller_params(a));
  const auto pb = std::get<rt::PidControllerParams>(config::controller_params(b));
  EXPECT_EQ(pa.pid.kp, 2000.0);
  EXPECT_EQ(pa.pid.kp, pb.pid.kp);
  EXPECT_EQ(pa.pid.ki, pb.pid.ki);
  EXPECT_EQ(pa.axis.sample_time_s, pb.axis.sample_time_s);
  EXPECT_THROW((void)config::parse_json(R"({"pid": {"kp": "x"}})"), config::ConfigError);
  EXPECT_THROW((void)config::parse_json(R"({"pidd": {}})"), config::ConfigError);
  EXPECT_THROW((void)config::parse_json("{"), config::ConfigError);
  EXPECT_THROW((void)config::parse_json(std::string(100000, '[') + std::string(100000, ']')), config::ConfigError);
  std::string deep;
  for (int i = 0; i < 10000; ++i) deep += "{\"a\":";
  deep += "1" + std::string(10000, '}');
  EXPECT_THROW((void)config::parse_json(deep), config::ConfigError);
  EXPECT_THROW((void)config::parse_json(R"({"controller": {"type": null}})"), config::ConfigError);
  // JSON's stand-ins for the numbers it cannot write.
  EXPECT_TRUE(std::isinf(config::parse_json(R"({"controller": {"kd_max_rad_s": "inf"}})").controller.gains.kd_max_rad_s));
  char err[256];
  ehs_rt_controller* c = nullptr;
  EXPECT_EQ(ehs_config_create_from_json(R"({"pid": {"kp": -1}})", &c, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_STREQ(err, (io_message("[pid]\nkp = -1\n")).c_str());
  EXPECT_EQ(ehs_config_create_from_json(nullptr, &c, err, sizeof err), EHS_RT_NULL_ARGUMENT);
}

TEST(Config, CStructCoversEveryFieldWithItsUnit) {
  config::ControllerConfig c;
  const auto p = config::c_params(c);
  EXPECT_EQ(p.struct_name, "ehs_rt_params");
  bool saw_mass = false;
  for (const auto& f : p.fields) {
    if (f.name == "m_kg") {
      saw_mass = true;
      EXPECT_EQ(f.unit, "kg");
      EXPECT_EQ(f.key, "plant.m");
    }
    if (f.name == "kappa") {
      EXPECT_EQ(f.key, "controller.kappa");
    }
    if (f.name == "observer_bandwidth_rad_s") {
      EXPECT_EQ(f.unit, "rad/s");
    }
  }
  EXPECT_TRUE(saw_mass);
  // Without fields lost: one per field of the struct (sizes add up: doubles and ints).
  std::size_t bytes = sizeof(std::size_t);
  for (const auto& f : p.fields) bytes += f.type == "double" ? sizeof(double) : sizeof(int);
  EXPECT_LE(bytes, sizeof(ehs_rt_params));
  EXPECT_GT(bytes + 16, sizeof(ehs_rt_params));
}

TEST(Config, AScenarioIsAConfigurationUnderTheLibrarysRules) {
  // ehs export reads the configuration of a scenario from the scenario itself: the same keys and
  // values as its resolved TOML read back by this library, and the same refusals.
  scenario::Scenario s = scenario::load_scenario(kScenario, {{"controller.k1", "311.5"}, {"pid.kp", "7"}});
  const config::ControllerConfig& c = s;
  EXPECT_EQ(config::validate(c), "");
  const config::ControllerConfig back = config::parse_toml(scenario::to_toml(s));
  const auto a = config::keys(c), b = config::keys(back);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].key, b[i].key);
    EXPECT_EQ(a[i].value, b[i].value) << a[i].key;
    EXPECT_EQ(a[i].unit, b[i].unit) << a[i].key;
  }
  // A row with its own section (p_vff, through the C ABI): its section read back too.
  s.controller.type = "p_vff";
  s.section<rt::PVelocityFfParams>().kp_1_s = 123.0;
  const config::ControllerConfig pv = config::parse_toml(scenario::to_toml(s));
  EXPECT_EQ(pv.controller.type, "p_vff");
  EXPECT_EQ(pv.section<rt::PVelocityFfParams>().kp_1_s, 123.0);
  EXPECT_EQ(config::validate(c), "");
  // A type the library does not create: refused by validate() as the reader refuses its name.
  s.controller.type = "no_such";  // c is s
  std::string read_back;
  try {
    (void)config::parse_toml(scenario::to_toml(s));
  } catch (const config::ConfigError& e) {
    read_back = e.what();
  }
  // (Every registry row is created here now, so the refusal of a row this library does not
  // create has no case today; an unknown name is refused by both, naming the key and the value.)
  const std::string validated = config::validate(c);
  EXPECT_NE(read_back.find("controller.type: \"no_such\" is not allowed"), std::string::npos) << read_back;
  EXPECT_EQ(validated.rfind("controller.type: ", 0), 0u) << validated;
  EXPECT_NE(validated.find("\"no_such\""), std::string::npos) << validated;
}

}  // namespace
#endif

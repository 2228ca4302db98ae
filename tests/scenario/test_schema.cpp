// SPDX-License-Identifier: BSD-3-Clause
// The schema (ehs/scenario/schema.hpp): the scenario is the controller configuration plus the
// simulation's sections. Every section of config::ControllerConfig is a section of the scenario
// (the same object, name and meaning); the sections the configuration library skips in a
// scenario file (config::kSimulationSections, a list the library keeps because it cannot see the
// scenario) are derived here from the two descriptions; a const scenario is described in place.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "ehs/config/controller_config.hpp"
#include "ehs/scenario/scenario.hpp"

namespace {

using namespace ehs;

// Each top-level section of a description: its address, name and meaning, in order.
struct TopSections {
  struct Entry {
    const void* at;
    std::string name, doc;
  };
  std::vector<Entry> entries;
  template <class Sub>
  void section(Sub& sub, const param::Info& i) {
    entries.push_back({&sub, std::string(i.name), std::string(i.doc)});
  }
  [[nodiscard]] std::set<std::string> names() const {
    std::set<std::string> n;
    for (const auto& e : entries) n.insert(e.name);
    return n;
  }
};

TEST(Schema, EveryConfigurationSectionIsTheScenarios) {
  const scenario::Scenario s;
  const config::ControllerConfig& c = s;  // the scenario is a configuration
  TopSections of_scenario, of_config;
  param::describe(s, of_scenario);
  param::describe(c, of_config);
  ASSERT_FALSE(of_config.entries.empty());
  for (const auto& e : of_config.entries) {
    SCOPED_TRACE(e.name);
    const auto it = std::find_if(of_scenario.entries.begin(), of_scenario.entries.end(),
                                 [&](const TopSections::Entry& x) { return x.name == e.name; });
    ASSERT_NE(it, of_scenario.entries.end()) << "the scenario does not describe [" << e.name << "]";
    EXPECT_EQ(it->at, e.at) << "another object than the configuration's";
    EXPECT_EQ(it->doc, e.doc);
  }
  // Described once each.
  EXPECT_EQ(of_scenario.names().size(), of_scenario.entries.size());
}

TEST(Schema, SimulationSectionsAreDerivedFromTheTwoDescriptions) {
  const scenario::Scenario s;
  const config::ControllerConfig c;
  TopSections of_scenario, of_config;
  param::describe(s, of_scenario);
  param::describe(c, of_config);
  // The scenario's sections that are not the configuration's, less the controllers' own sections
  // (config::kSimulationOnlySections, from the registry), plus the tables other loaders own.
  std::set<std::string> derived;
  for (const auto& n : of_scenario.names()) {
    const bool own = std::find(config::kSimulationOnlySections.begin(), config::kSimulationOnlySections.end(), n) !=
                     config::kSimulationOnlySections.end();
    if (!of_config.names().count(n) && !own) derived.insert(n);
  }
  for (const char* f : scenario::kForeignSections) derived.insert(f);
  const std::set<std::string> listed(config::kSimulationSections.begin(), config::kSimulationSections.end());
  EXPECT_EQ(listed, derived) << "config::kSimulationSections is not the scenario's sections minus the configuration's";
  EXPECT_EQ(listed.size(), config::kSimulationSections.size()) << "a name listed twice";
}

// A visitor that only reads: const references, so it walks a const object in place.
struct Addresses {
  std::map<std::string, const void*> at;
  std::string prefix;
  void number(const double& x, const param::Info& i, const param::Range&) { at[prefix + std::string(i.name)] = &x; }
  template <class Int>
  void integer(const Int& x, const param::Info& i, const param::Range&) {
    at[prefix + std::string(i.name)] = &x;
  }
  void flag(const bool& x, const param::Info& i) { at[prefix + std::string(i.name)] = &x; }
  template <class E>
  void choice(const E& x, const param::Info& i, const param::Choices<E>&) {
    at[prefix + std::string(i.name)] = &x;
  }
  void text(const std::string& x, const param::Info& i, param::TextRule) { at[prefix + std::string(i.name)] = &x; }
  void keyword(const std::string& x, const param::Info& i, const param::Names&) {
    at[prefix + std::string(i.name)] = &x;
  }
  template <class Sub>
  void section(const Sub& sub, const param::Info& i) {
    const std::string saved = prefix;
    prefix += std::string(i.name) + ".";
    param::describe(sub, *this);
    prefix = saved;
  }
  template <class Sub>
  void inline_fields(const Sub& sub) {
    param::describe(sub, *this);
  }
};

TEST(Schema, AConstScenarioIsDescribedInPlace) {
  const scenario::Scenario s;
  Addresses a;
  param::describe(s, a);
  EXPECT_EQ(a.at.at("plant.m"), &s.plant.m_kg);
  EXPECT_EQ(a.at.at("scenario.name"), &s.name);
  EXPECT_EQ(a.at.at("controller.type"), &s.controller.type);
  EXPECT_EQ(a.at.at("sensors.position.adc_bits"), &s.sensors.position.adc_bits);
  EXPECT_EQ(a.at.at("p_vff.kp_1_s"), &s.section<rt::PVelocityFfParams>().kp_1_s);
  EXPECT_EQ(a.at.size(), scenario::scenario_keys().size());
}

}  // namespace

// SPDX-License-Identifier: BSD-3-Clause
// The registry rows (ehs/config/controller_rows.hpp) as the scenario uses them: a row's own
// section is a section of the scenario, at the place the row's params() reads.
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <string>

#include "ehs/config/controller_rows.hpp"
#include "ehs/scenario/scenario.hpp"

namespace {

using namespace ehs;

// The address of each top-level section of a description.
struct SectionAddresses {
  std::map<std::string, const void*> at;
  template <class Sub>
  void section(Sub& sub, const param::Info& i) {
    at[std::string(i.name)] = &sub;
  }
};

template <class R>
void expect_own_section(scenario::Scenario& s, const SectionAddresses& a, int& checked) {
  if constexpr (config::rows::kHasOwnSection<R>) {
    SCOPED_TRACE(std::string(R::name));
    const std::string name(R::section.name);
    ASSERT_EQ(a.at.count(name), 1u) << name << " is not a scenario section";
    EXPECT_EQ(a.at.at(name), &s.section<typename R::Section>());
    EXPECT_NE(std::string(R::sections).find(name), std::string::npos)
        << "row.sections does not list " << name;
    EXPECT_EQ(R::params(s).validate(), "");  // the defaults are valid
    ++checked;
  }
}

template <class... R>
int expect_own_sections(config::rows::List<R...>) {
  scenario::Scenario s;
  SectionAddresses a;
  param::describe(s, a);
  int checked = 0;
  (expect_own_section<R>(s, a, checked), ...);
  return checked;
}

template <class... R>
int own_section_count(config::rows::List<R...>) {
  return (int{config::rows::kHasOwnSection<R>} + ... + 0);
}

TEST(ControllerRows, OwnSectionsAreTheScenariosSections) {
  const int rows = own_section_count(config::rows::Registry{});
  EXPECT_GE(rows, 1);  // p_vff's [p_vff]
  EXPECT_EQ(expect_own_sections(config::rows::Registry{}), rows);
}

// The configuration library holds the own section of every row it creates (a row with a C ABI
// struct), at the place the row's params() reads; it skips those of the others.
template <class R>
void expect_config_section(config::ControllerConfig& c, const SectionAddresses& a, int& held) {
  if constexpr (config::rows::kHasOwnSection<R>) {
    const std::string name(R::section.name);
    const auto skipped = std::find(config::kSimulationOnlySections.begin(), config::kSimulationOnlySections.end(), name);
    if constexpr (config::rows::kHasCStruct<R>) {
      SCOPED_TRACE(std::string(R::name));
      ASSERT_EQ(a.at.count(name), 1u) << name << " is not a section of ControllerConfig";
      EXPECT_EQ(a.at.at(name), &c.section<typename R::Section>());
      EXPECT_EQ(skipped, config::kSimulationOnlySections.end());
      EXPECT_EQ(R::params(c).validate(), "");
      ++held;
    } else {
      EXPECT_NE(skipped, config::kSimulationOnlySections.end()) << name;
    }
  }
}
template <class... R>
int config_sections(config::rows::List<R...>) {
  config::ControllerConfig c;
  SectionAddresses a;
  ehs::param::describe(c, a);
  int held = 0;
  (expect_config_section<R>(c, a, held), ...);
  return held;
}

TEST(ControllerRows, TheConfigurationHoldsTheOwnSectionsOfTheRowsItCreates) {
  const int held = config_sections(config::rows::Registry{});
  EXPECT_EQ(held + static_cast<int>(std::size(config::kSimulationOnlySections)),
            own_section_count(config::rows::Registry{}));
  EXPECT_GE(held, 1);  // p_vff, through the C ABI
}

}  // namespace

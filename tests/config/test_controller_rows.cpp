// SPDX-License-Identifier: BSD-3-Clause
// The registry rows (ehs/config/controller_rows.hpp) as the scenario uses them: a row's own
// section is a section of the scenario, at the place the row's params() reads.
#include <gtest/gtest.h>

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

TEST(ControllerRows, OwnSectionsAreTheScenariosSections) {
  EXPECT_EQ(expect_own_sections(config::rows::Registry{}),
            static_cast<int>(std::size(config::kSimulationOnlySections)));
}

}  // namespace

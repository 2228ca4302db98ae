// SPDX-License-Identifier: BSD-3-Clause
// trace.csv formatted on a second thread while the run goes (results/trace_formatter.hpp) is the same
// bytes as trace.csv formatted from the finished trace.
#include <gtest/gtest.h>

#include <string>

#include "ehs/results/output.hpp"
#include "ehs/studies/runner.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/results/trace_formatter.hpp"

namespace {

using namespace ehs;

std::string paper(const std::string& name) { return std::string(EHS_SOURCE_DIR) + "/scenarios/paper/" + name + ".toml"; }

studies::RunOutcome run(const std::vector<scenario::Override>& sets) {
  const scenario::Scenario s = scenario::load_scenario(paper("fig1_sine"), sets);
  studies::RunOptions options;
  options.format_trace_csv = true;
  return studies::run_scenario(s, options);
}

TEST(TraceFormatter, ContinuousRunGivesTheBytesOfTheFinishedTrace) {
  const studies::RunOutcome o = run({{"sim.duration_s", "1.5"}});
  ASSERT_EQ(o.result.status, sim::RunStatus::Completed);
  ASSERT_EQ(o.result.trace.size(), 1501u);  // more than two blocks of rows, the last one partial
  EXPECT_EQ(o.trace_csv, results::trace_csv(o.result.trace));
}

TEST(TraceFormatter, RunThatStoppedHasTheRowsItRan) {
  // A step budget of 1000 + 100 per simulated second: spent before the 4 s end.
  const studies::RunOutcome o = run({{"sim.max_steps_per_s", "100"}});
  ASSERT_EQ(o.result.status, sim::RunStatus::Diverged);
  ASSERT_GT(o.result.trace.size(), 1u);
  ASSERT_LT(o.result.trace.size(), 4001u);
  EXPECT_EQ(o.trace_csv, results::trace_csv(o.result.trace));
}

TEST(TraceFormatter, RowsGivenDirectlyInAnyNumber) {
  for (std::size_t n : {0u, 1u, 511u, 512u, 513u, 2048u}) {
    std::vector<sim::TraceRow> rows(n);
    for (std::size_t i = 0; i < n; ++i) {
      rows[i].t = 1e-3 * static_cast<double>(i);
      rows[i].x1 = 0.02 * std::sin(rows[i].t) - 1e-9 * static_cast<double>(i);
      rows[i].u = -3.25e-7 * static_cast<double>(i * i);
    }
    results::TraceCsvFormatter f;
    for (const auto& r : rows) f.sample(r);
    EXPECT_EQ(f.finish(), results::trace_csv(rows)) << n;
  }
}

TEST(TraceFormatter, LongTraceIsNotHeldAsText) {
  // 1e5 rows and more are formatted while written (run_files), not held.
  const studies::RunOutcome o = run({{"sim.duration_s", "1.0"}, {"sim.output_interval_s", "1e-5"}});
  EXPECT_EQ(o.result.trace.size(), 100001u);
  EXPECT_TRUE(o.trace_csv.empty());
}

TEST(TraceFormatter, OptionOffLeavesNoText) {
  const scenario::Scenario s = scenario::load_scenario(paper("fig1_sine"), {{"sim.duration_s", "0.2"}});
  EXPECT_TRUE(studies::run_scenario(s).trace_csv.empty());
}

}  // namespace

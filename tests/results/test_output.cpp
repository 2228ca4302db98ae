// SPDX-License-Identifier: BSD-3-Clause
// Outputs: metrics streamed as the run goes equal the metrics of the whole trace; trace.csv bytes;
// the scenario file rules; the --out rules; publication as a whole (staging, failure, stale
// staging of dead processes).
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "ehs/analysis/comparison.hpp"
#include "ehs/analysis/metrics.hpp"
#include "ehs/studies/compare.hpp"
#include "ehs/scenario/input_file.hpp"
#include "ehs/results/output.hpp"
#include "ehs/results/publication.hpp"
#include "ehs/studies/runner.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/results/trace_columns.hpp"
#include "ehs/sim/sampled_loop.hpp"

using namespace ehs;
namespace fs = std::filesystem;

namespace {

std::string paper(const std::string& name) { return std::string(EHS_SOURCE_DIR) + "/scenarios/paper/" + name + ".toml"; }

void expect_rel(double a, double b, const char* what) {
  EXPECT_LE(std::abs(a - b), 1e-12 * std::max(std::abs(a), std::abs(b))) << what << ": " << a << " vs " << b;
}

void expect_same(const analysis::TrackingMetrics& a, const analysis::TrackingMetrics& b) {
  expect_rel(a.peak_error_m, b.peak_error_m, "peak");
  expect_rel(a.steady_peak_error_m, b.steady_peak_error_m, "steady peak");
  expect_rel(a.rms_error_m, b.rms_error_m, "rms");
  expect_rel(a.steady_rms_error_m, b.steady_rms_error_m, "steady rms");
  expect_rel(a.max_abs_current_mA, b.max_abs_current_mA, "max |u|");
  expect_rel(a.current_total_variation_mA, b.current_total_variation_mA, "current TV");
  expect_rel(a.duration_s, b.duration_s, "duration");
  EXPECT_GT(a.steady_peak_error_m, 0.0);
}

// The full trace of a sampled scenario (every sample), as the loop gave it before streaming.
sim::RunResult full_sampled_trace(const scenario::Scenario& s) {
  const auto c = scenario::make_controller(s);
  return sim::simulate_sampled(scenario::sampled_spec(s), *c);
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/ehs-outputs-XXXXXX";
    path = ::mkdtemp(tmpl);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

std::vector<std::string> staging_left(const fs::path& parent) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(parent)) {
    const std::string n = e.path().filename().string();
    if (n.find(".staging-") != std::string::npos || n.find(".old-") != std::string::npos) v.push_back(n);
  }
  return v;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const scenario::ScenarioError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

// A real sampled run, decimated trace (every 10th sample): the streamed metrics are those of the
// whole trace, and only the decimated rows are kept.
TEST(Outputs, StreamedMetricsEqualTheWholeTraceSampled) {
  const scenario::Scenario s =
      scenario::load_scenario(paper("experiment_1khz"), {{"sim.duration_s", "2.0"}, {"sim.output_interval_s", "0.01"}});
  const studies::RunOutcome o = studies::run_scenario(s);
  const sim::RunResult full = full_sampled_trace(s);
  ASSERT_EQ(full.trace.size(), 2001u);
  EXPECT_EQ(o.result.trace.size(), 201u);  // every 10th of 2001 samples
  for (std::size_t i = 0; i < o.result.trace.size(); ++i) EXPECT_EQ(o.result.trace[i].x1, full.trace[10 * i].x1) << i;
  expect_same(o.metrics, analysis::tracking_metrics(full.trace));
}

TEST(Outputs, StreamedMetricsEqualTheWholeTraceContinuous) {
  const scenario::Scenario s = scenario::load_scenario(paper("fig1_sine"), {{"sim.duration_s", "1.0"}});
  const studies::RunOutcome o = studies::run_scenario(s);
  expect_same(o.metrics, analysis::tracking_metrics(o.result.trace));
}

// A run that stops early: "steady" is the second half of what was run, as for the whole trace.
TEST(Outputs, StreamedMetricsOfARunThatStopped) {
  const scenario::Scenario s = scenario::load_scenario(paper("experiment_1khz"),
                                           {{"axis.stroke_m", "0.01"}, {"reference.amplitude_m", "0.009"}, {"reference.frequency_Hz", "2"},
                                            {"controller.k1", "3000"}, {"sim.output_interval_s", "0.01"}});
  const studies::RunOutcome o = studies::run_scenario(s);
  ASSERT_EQ(o.result.status, sim::RunStatus::Diverged);
  const sim::RunResult full = full_sampled_trace(s);
  ASSERT_EQ(full.status, sim::RunStatus::Diverged);
  expect_same(o.metrics, analysis::tracking_metrics(full.trace));
  EXPECT_LT(o.metrics.duration_s, 4.0);
  // Without the second pass the steady part is what was reached of the planned second half.
  studies::RunOptions once;
  once.exact_metrics_if_stopped = false;
  const studies::RunOutcome q = studies::run_scenario(s, once);
  EXPECT_EQ(q.metrics.duration_s, 4.0);
  EXPECT_EQ(q.metrics.peak_error_m, o.metrics.peak_error_m);
}

// ehs compare's metrics (phase lag on the kept steady part only) equal those of the whole trace.
TEST(Outputs, ComparisonMetricsEqualTheWholeTrace) {
  const scenario::Scenario s =
      scenario::load_scenario(paper("table2"), {{"sim.duration_s", "2.0"}, {"sim.output_interval_s", "0.01"}});
  const auto runs = studies::compare_controllers(s, {"proposed", "pid"});
  for (const auto& r : runs) {
    const analysis::ComparisonMetrics want = analysis::comparison_metrics(full_sampled_trace(r.scenario));
    const auto& got = r.metrics;
    EXPECT_EQ(got.completed, want.completed);
    expect_rel(got.peak_error_m, want.peak_error_m, "peak");
    expect_rel(got.steady_peak_error_m, want.steady_peak_error_m, "steady peak");
    expect_rel(got.rms_error_m, want.rms_error_m, "rms");
    expect_rel(got.steady_rms_error_m, want.steady_rms_error_m, "steady rms");
    expect_rel(got.phase_lag_s, want.phase_lag_s, "phase lag");
    expect_rel(got.peak_current_mA, want.peak_current_mA, "peak current");
    expect_rel(got.current_total_variation_mA, want.current_total_variation_mA, "TV");
    expect_rel(got.steady_current_total_variation_mA, want.steady_current_total_variation_mA, "steady TV");
    EXPECT_TRUE(std::isfinite(got.phase_lag_s));
    EXPECT_EQ(r.outcome.result.trace.size(), 201u);
  }
}

// trace.csv values: the bytes of printf's %.10g, over magnitudes from denormal to huge.
// The base columns, and all of them (a two-chamber plant's trace).
TEST(Outputs, TraceCsvHasTheBytesOfPrintf10g) {
  for (const std::size_t columns : {sim::kBaseTraceColumnCount, sim::kTraceColumnCount}) {
  std::mt19937_64 g(7);
  std::uniform_real_distribution<double> mant(-10.0, 10.0);
  std::vector<sim::TraceRow> rows(4000);
  std::string want;
  for (std::size_t i = 0; i < columns; ++i) {
    want += sim::kTraceColumns[i];
    want += i + 1 < columns ? ',' : '\n';
  }
  for (auto& r : rows) {
    double* v = &r.t;
    for (std::size_t i = 0; i < columns; ++i) {
      const int e = static_cast<int>(g() % 640) - 320;
      const auto pick = g() % 12;
      if (pick == 0) {
        v[i] = static_cast<double>(g() % 100000) * 1e-3;
      } else if (pick == 1 && i > 0) {
        v[i] = v[g() % i];  // repeats an earlier column of the row (copied, not formatted again)
      } else if (pick == 2) {
        const double special[] = {0.0, -0.0, INFINITY, -INFINITY, 1e-320, 9.9999999995, 0.00012345678905};
        v[i] = special[g() % 7];
      } else {
        v[i] = mant(g) * std::pow(10.0, e);
      }
      char buf[64];
      std::snprintf(buf, sizeof buf, "%.10g", v[i]);
      want += buf;
      want += i + 1 < columns ? ',' : '\n';
    }
  }
  EXPECT_EQ(results::trace_csv(rows, columns), want);
  }
}

TEST(Outputs, TraceColumnsSidecarNamesEveryColumnWithAUnit) {
  const scenario::Scenario s = scenario::load_scenario(paper("fig1_sine"));
  const auto cols = results::trace_columns(s);
  ASSERT_EQ(cols.size(), sim::kBaseTraceColumnCount);
  ASSERT_EQ(cols.size(), results::trace_column_count(s));
  for (std::size_t i = 0; i < cols.size(); ++i) {
    EXPECT_EQ(cols[i].name, sim::kTraceColumns[i]);
    EXPECT_FALSE(cols[i].unit.empty()) << cols[i].name;
    EXPECT_FALSE(cols[i].meaning.empty()) << cols[i].name;
  }
  EXPECT_EQ(cols[4].unit, "Pa");
  EXPECT_EQ(cols[13].unit, "m/s^3");  // the proposed controller's disturbance estimate
  const std::string js = results::trace_columns_json(s);
  EXPECT_NE(js.find("\"unit\": \"mA\""), std::string::npos);
  scenario::Scenario b = s;
  b.controller.type = "backstepping";
  EXPECT_EQ(results::trace_columns(b)[12].unit, "Pa");  // (72) uses the load pressure
}

TEST(Outputs, ScenarioFileMustBeARegularFileUnderTheCap) {
  TempDir tmp;
  const std::string dir = tmp.path.string();
  std::string e = error_of([&] { (void)scenario::read_scenario_text(dir); });
  EXPECT_NE(e.find(dir + ": is a directory"), std::string::npos) << e;
  EXPECT_NE(e.find("must be a regular file"), std::string::npos) << e;
  e = error_of([&] { (void)scenario::read_scenario_text("/dev/zero"); });
  EXPECT_NE(e.find("/dev/zero: is a character device"), std::string::npos) << e;
  const fs::path fifo = tmp.path / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  e = error_of([&] { (void)scenario::read_scenario_text(fifo.string()); });  // does not block
  EXPECT_NE(e.find("is a FIFO"), std::string::npos) << e;
  const fs::path big = tmp.path / "big.toml";
  std::ofstream(big) << std::string(scenario::kMaxScenarioFileBytes + 1, '#');
  e = error_of([&] { (void)scenario::read_scenario_text(big.string()); });
  EXPECT_NE(e.find("has 1048577 bytes"), std::string::npos) << e;
  const fs::path ok = tmp.path / "ok.toml";
  std::ofstream(ok) << std::string(scenario::kMaxScenarioFileBytes, '#');
  EXPECT_EQ(scenario::read_scenario_text(ok.string()).size(), scenario::kMaxScenarioFileBytes);
  e = error_of([&] { (void)scenario::load_scenario(dir); });  // the loader goes through the same rule
  EXPECT_NE(e.find("is a directory"), std::string::npos) << e;
}

TEST(Outputs, OutMustBeANewPathOrAResultsDirectory) {
  TempDir tmp;
  const fs::path file = tmp.path / "existing-file.txt";
  std::ofstream(file) << "keep\n";
  const fs::path dangling = tmp.path / "dangling";
  fs::create_symlink(tmp.path / "nowhere", dangling);
  const fs::path other = tmp.path / "other";
  fs::create_directory(other);
  std::ofstream(other / "notes.txt") << "mine\n";
  const std::pair<std::string, std::string> cases[] = {
      {"", "is empty"},
      {file.string(), "exists and is not a directory"},
      {(file / "below").string(), "is not a directory (--out would be below a file)"},
      {dangling.string(), "dangling"},
      {other.string(), "neither empty nor an ehs result"},
      {"/", "root"},
  };
  for (const auto& [out, needle] : cases) {
    const std::string e = error_of([&] { results::check_output_dir(out); });
    EXPECT_EQ(e.rfind("--out ", 0), 0u) << out << ": " << e;
    EXPECT_NE(e.find(needle), std::string::npos) << out << ": " << e;
    EXPECT_NE(e.find("--out must name a directory"), std::string::npos) << e;
  }
  EXPECT_EQ(read_file(file), "keep\n");
  EXPECT_EQ(read_file(other / "notes.txt"), "mine\n");
  EXPECT_EQ(error_of([&] { results::check_output_dir((tmp.path / "new" / "deeper").string()); }), "");
  fs::create_directory(tmp.path / "empty");
  EXPECT_EQ(error_of([&] { results::check_output_dir((tmp.path / "empty").string()); }), "");
}

TEST(Outputs, PublicationReplacesTheDirectoryAsAWhole) {
  TempDir tmp;
  const fs::path out = tmp.path / "res";
  results::publish_directory(out.string(), {{"metrics.json", std::string("1\n")}, {"sub/a.txt", std::string("a1\n")}});
  EXPECT_EQ(read_file(out / "metrics.json"), "1\n");
  results::publish_directory(out.string(), {{"metrics.json", std::string("2\n")}});
  EXPECT_EQ(read_file(out / "metrics.json"), "2\n");
  EXPECT_FALSE(fs::exists(out / "sub"));  // the old directory went as a whole
  EXPECT_TRUE(staging_left(tmp.path).empty());
  // A file that would leave the directory is refused.
  EXPECT_THROW(results::publish_directory(out.string(), {{"../escape.txt", std::string("x")}}), std::runtime_error);
  EXPECT_FALSE(fs::exists(tmp.path / "escape.txt"));
  EXPECT_EQ(read_file(out / "metrics.json"), "2\n");
}

TEST(Outputs, InjectedFailureAtEveryStepLeavesTheOldResult) {
  TempDir tmp;
  const fs::path out = tmp.path / "res";
  results::publish_directory(out.string(), {{"metrics.json", std::string("old\n")}});
  for (const char* step : {"staged", "written", "locked"}) {
    ::setenv("EHS_TEST_FAIL_AT", step, 1);
    EXPECT_THROW(results::publish_directory(out.string(), {{"metrics.json", std::string("new\n")}}), std::runtime_error)
        << step;
    ::unsetenv("EHS_TEST_FAIL_AT");
    EXPECT_EQ(read_file(out / "metrics.json"), "old\n") << step;
    EXPECT_TRUE(staging_left(tmp.path).empty()) << step;
  }
  // After the swap a failure no longer undoes the new result (it is complete), and nothing is left.
  ::setenv("EHS_TEST_FAIL_AT", "swapped", 1);
  EXPECT_THROW(results::publish_directory(out.string(), {{"metrics.json", std::string("new\n")}}), std::runtime_error);
  ::unsetenv("EHS_TEST_FAIL_AT");
  EXPECT_EQ(read_file(out / "metrics.json"), "new\n");
  EXPECT_TRUE(staging_left(tmp.path).empty());
}

TEST(Outputs, StaleStagingOfDeadProcessesIsRemoved) {
  TempDir tmp;
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // child's pid is now dead
  const fs::path dead = tmp.path / (".res.staging-" + std::to_string(child) + "-0");
  const fs::path live = tmp.path / ".res.staging-1-0";  // pid 1 lives
  const fs::path other = tmp.path / (".resx.staging-" + std::to_string(child) + "-0");  // another DIR's, dead too
  const fs::path other_old = tmp.path / (".resx.old-" + std::to_string(child));  // resx missing: left to its run
  const fs::path gone_old = tmp.path / (".resy.old-" + std::to_string(child));  // resy exists: garbage
  fs::create_directory(tmp.path / "resy");
  for (const auto& d : {dead, live, other, other_old, gone_old}) {
    fs::create_directories(d / "sub");
    std::ofstream(d / "sub" / "trace.csv") << "partial";
  }
  // A DIR moved aside by a process killed before its new DIR was renamed in: put back.
  const fs::path aside = tmp.path / (".res.old-" + std::to_string(child));
  fs::create_directory(aside);
  std::ofstream(aside / "metrics.json") << "old\n";
  results::check_output_dir((tmp.path / "res").string());
  {
    results::Publication p((tmp.path / "res").string());
    EXPECT_FALSE(fs::exists(dead));
    EXPECT_TRUE(fs::exists(live));
    EXPECT_FALSE(fs::exists(other));
    EXPECT_TRUE(fs::exists(other_old));
    EXPECT_FALSE(fs::exists(gone_old));
    EXPECT_TRUE(fs::exists(tmp.path / "resy"));
    EXPECT_FALSE(fs::exists(aside));
    EXPECT_EQ(read_file(tmp.path / "res" / "metrics.json"), "old\n");
  }
}

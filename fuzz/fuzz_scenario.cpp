// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: arbitrary bytes as a scenario file, through the path of `ehs run`
// (scenario::parse_scenario with its checks, then studies::run_scenario and studies::run_files), with the run
// cut short by overrides so that one input takes milliseconds. Bad input must end in
// scenario::ScenarioError; anything else escaping (another exception, a crash, a sanitizer report) is a
// finding. Checked as well: the nesting scanner counts at least the depth toml++ builds; the resolved scenario (scenario::to_toml) loads again and resolves to the
// same text, and a run either completes with a finite trace or stops with a message.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "ehs/studies/runner.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/scenario/toml_limits.hpp"
#include "fuzz_common.hpp"

namespace {

using ehs::scenario::Override;
using ehs::scenario::Scenario;
using ehs::scenario::ScenarioError;

std::string fmt_double(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

// Overrides that bound one run: at most 20 ms simulated, a small step budget and wall time.
std::vector<Override> short_run(const Scenario& s) {
  const bool sampled = s.sim.mode == ehs::scenario::SimMode::Sampled;
  double duration = std::min(s.sim.run.duration_s, 0.02);
  if (sampled) duration = std::max(duration, s.axis.sample_time_s);
  std::vector<Override> o = {{"sim.duration_s", fmt_double(duration)},
                             {"sim.max_steps_per_s", "1e5"},
                             {"sim.max_wall_time_s", "2"},
                             {"sim.max_trace_rows", "20001"}};
  if (s.sim.run.output_interval_s > duration) o.push_back({"sim.output_interval_s", fmt_double(duration)});
  return o;
}

}  // namespace

// Nodes on the longest path below `n` (a leaf counts one, as the scanner counts it).
int tree_depth(const toml::node& n) {
  int below = 0;
  if (const auto* t = n.as_table()) {
    for (const auto& [k, v] : *t) below = std::max(below, tree_depth(v));
  } else if (const auto* a = n.as_array()) {
    for (const auto& v : *a) below = std::max(below, tree_depth(v));
  }
  return 1 + below;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // The scanner never under-counts what the TOML parser builds (else deep input could get past it).
  if (const int scanned = ehs::scenario::toml_nesting_depth(text); scanned <= ehs::scenario::kMaxTomlDepth) {
    try {
      const toml::table parsed = toml::parse(text);
      const int built = tree_depth(parsed) - 1;  // the root table is not a level
      EHS_FUZZ_CHECK(built <= scanned, "the scanner counted %d levels, the parser built %d", scanned, built);
    } catch (const toml::parse_error&) {
    }
  }
  Scenario s;
  try {
    s = ehs::scenario::parse_scenario(text, "fuzz.toml");
  } catch (const ScenarioError&) {
    return 0;  // refused with a message: the expected outcome for most inputs
  }
  // The resolved scenario loads again and resolves to the same text.
  const std::string resolved = ehs::scenario::to_toml(s);
  try {
    const Scenario again = ehs::scenario::parse_scenario(resolved, "resolved.toml");
    EHS_FUZZ_CHECK(ehs::scenario::to_toml(again) == resolved, "to_toml does not round-trip");
  } catch (const ScenarioError& e) {
    EHS_FUZZ_CHECK(false, "the resolved scenario does not load: %s", e.what());
  }
  Scenario short_s;
  try {
    short_s = ehs::scenario::parse_scenario(text, "fuzz.toml", short_run(s));
  } catch (const ScenarioError&) {
    return 0;  // e.g. a sample time that no longer fits the shortened run
  }
  try {
    const ehs::studies::RunOutcome o = ehs::studies::run_scenario(short_s);
    if (o.result.status == ehs::sim::RunStatus::Diverged) {
      EHS_FUZZ_CHECK(!o.result.message.empty(), "a stopped run without a message");
      return 0;
    }
    EHS_FUZZ_CHECK(!o.result.trace.empty(), "a completed run without a trace");
    for (const auto& r : o.result.trace) {
      EHS_FUZZ_CHECK(std::isfinite(r.t) && std::isfinite(r.x1) && std::isfinite(r.u), "non-finite trace row at t = %g",
                     r.t);
    }
    const auto files = ehs::studies::run_files(short_s, o);
    EHS_FUZZ_CHECK(files.size() == 4, "run_files gave %zu files (trace.csv, trace.columns.json, metrics.json, scenario.toml)", files.size());
  } catch (const ScenarioError&) {
    return 0;  // refused at setup (e.g. a controller's own rule)
  }
  return 0;
}

// SPDX-License-Identifier: BSD-3-Clause
// ehs check FILE [--set KEY=VALUE]... [--worst-case] [--json PATH]: the pre-flight check of a
// sampled proposed design (docs/design-tools.md). Exit codes: 0 stable, 4 marginal, 5 unstable,
// 2 bad input, 3 the check spent sim.max_wall_time_s, 1 anything else.
#include <fmt/format.h>

#include <fstream>

#include "commands.hpp"
#include "ehs/results/publication.hpp"
#include "ehs/analysis/sampled_check.hpp"
#include "ehs/studies/design.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::app {

namespace {

void print_report(const analysis::SampledCheckReport& r) {
  fmt::print("  spectral radius of the linearised sampled loop: max {:.4f} (t = {:.4g} s), median {:.4f}\n",
             r.max_spectral_radius, r.time_of_max_s, r.median_spectral_radius);
  fmt::print("  delay margin: {:.3g} ms beyond the configured delay ({:.2f} samples{})\n", r.delay_margin_s * 1e3,
             r.delay_margin_s / r.sample_time_s,
             r.delay_margin_s / r.sample_time_s >= analysis::kMaxDelayMarginSamples - 1e-9 ? ", search limit" : "");
  if (!(r.max_spectral_radius < 1.0)) {  // no margin to speak of: the nominal loop is already unstable
    fmt::print("  gain margin on the plant's b_u: none (the loop is unstable at the nominal b_u)\n");
  } else {
    fmt::print("  gain margin on the plant's b_u: x{:.3g} .. x{:.3g}\n", r.gain_margin_low, r.gain_margin_high);
  }
  fmt::print("  current needed {:.4g} mA of rated {:.4g} mA ({} saturated samples)\n", r.max_current_mA,
             r.rated_current_mA, r.saturated_samples);
  fmt::print("  k_d bound {:.4g} rad/s at Ts = {:.4g} ms; simulated steady peak error {:.4g} um{}\n", r.kd_bound_rad_s,
             r.sample_time_s * 1e3, r.steady_peak_error_m * 1e6,
             r.trajectory_completed ? "" : " (trajectory stopped early)");
  for (const auto& rule : r.broken_rules) fmt::print("  rule broken: {}\n", rule);
}

int check_exit_code(analysis::CheckVerdict v) {
  switch (v) {
    case analysis::CheckVerdict::Stable: return kExitOk;
    case analysis::CheckVerdict::Marginal: return kExitCheckMarginal;
    case analysis::CheckVerdict::Unstable: return kExitCheckUnstable;
  }
  return kExitError;
}

struct CheckOptions {
  std::string file, json;
  std::vector<std::string> sets;
  bool worst_case = false;
  std::size_t random_points = 16;
  std::uint64_t seed = 1;
  std::size_t window = analysis::SampledCheckOptions{}.window;
  bool along_simulated = false;
};

int run_check(const CheckOptions& opt, bool json) {
  if (json) results::check_output_file(opt.json, "--json");  // before any work (an empty name too)
  std::vector<scenario::Override> overrides;
  for (const auto& s : opt.sets) overrides.push_back(scenario::parse_override(s));
  const scenario::Scenario s = scenario::load_scenario(opt.file, overrides);
  analysis::SampledCheckOptions co;
  co.window = opt.window;
  co.along_reference = !opt.along_simulated;
  const analysis::SampledCheckReport r = studies::check_scenario(s, co);
  fmt::print("{}: {}{}\n", s.name, analysis::verdict_name(r.verdict), opt.worst_case ? " (the scenario as given)" : "");
  print_report(r);
  for (const auto& why : r.reasons) fmt::print("  reason: {}\n", why);
  analysis::CheckVerdict verdict = r.verdict;
  std::string report = studies::check_json(s, r);
  if (opt.worst_case) {
    const studies::WorstCase w = studies::worst_case_check(opt.file, overrides, opt.random_points, opt.seed);
    fmt::print("worst case over {} points of the box ({} vertices over the {} most influential parameters, {} random):\n",
               w.points_evaluated, w.vertices, w.vertex_keys.size(), w.random_points);
    fmt::print("  worst: {} (spectral radius {:.4f}, verdict {})\n", w.worst_label, w.worst.max_spectral_radius,
               analysis::verdict_name(w.worst.verdict));
    fmt::print("  replay: {}\n", w.replay);
    for (const auto& why : w.worst.reasons) fmt::print("  reason: {}\n", why);
    if (static_cast<int>(w.worst.verdict) > static_cast<int>(verdict)) verdict = w.worst.verdict;
    report = studies::check_json(s, r, &w);
    // One verdict for the exit code: the worse of the scenario's and the worst point's.
    fmt::print("verdict: {} (the worse of the scenario's and the worst case's)\n", analysis::verdict_name(verdict));
  }
  if (json) results::write_file_atomic(opt.json, report);
  return check_exit_code(verdict);
}

}  // namespace

void add_check_command(CLI::App& app, Runner& run) {
  auto opt = std::make_shared<CheckOptions>();
  auto* cmd = app.add_subcommand(
      "check", "Pre-flight check of a sampled design: spectral radius along the reference, margins, current, rules. "
               "Exit 0 stable, 4 marginal, 5 unstable");
  cmd->add_option("file", opt->file, "scenario file (TOML), sim.mode = \"sampled\", controller.type = \"proposed\"")
      ->required();
  cmd->add_option("--set", opt->sets, "override a key (repeatable)");
  cmd->add_flag("--worst-case", opt->worst_case,
                "search the [montecarlo] box (default +-20 %) at its vertices and random points; report the worst");
  cmd->add_option("--random-points", opt->random_points, "random points of the --worst-case search")
      ->capture_default_str()
      ->check(CLI::Range(std::size_t{0}, studies::kMaxRandomPoints));
  cmd->add_option("--seed", opt->seed, "seed of the --worst-case random points")->capture_default_str()->check(seed_validator());
  cmd->add_option("--json", opt->json, "also write the report as JSON to this file");
  cmd->add_option("--window", opt->window, "samples per window of the radius (1 = frozen-time radius)")
      ->capture_default_str()->check(CLI::Range(std::size_t{1}, studies::kMaxCheckWindow));
  cmd->add_flag("--along-simulated", opt->along_simulated,
                "linearise along the simulated trajectory instead of the reference");
  cmd->callback([&run, opt, cmd] {
    run = [opt, cmd] {
      try {
        return run_check(*opt, cmd->get_option("--json")->count() > 0);
      } catch (const analysis::CheckBudgetSpent& e) {  // a check that ran out of time went badly: exit 3
        fmt::print(stderr, "ehs: error: {}\n", e.what());
        return kExitDiverged;
      }
    };
  });
}

}  // namespace ehs::app

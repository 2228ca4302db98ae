// SPDX-License-Identifier: BSD-3-Clause
// ehs sweep FILE --key KEY --values v1,v2,.. [--key2 KEY --values2 ..] --out DIR: one run per
// value (or pair); sweep.csv, sweep.md and a plot (docs/design-tools.md).
#include <fmt/format.h>

#include <thread>

#include "commands.hpp"
#include "ehs/results/publication.hpp"
#include "ehs/studies/sweep.hpp"

namespace ehs::app {

void add_sweep_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string file, out, key, values, key2, values2;
    std::vector<std::string> sets;
    unsigned threads = 0;
    PlotOptions plots;
  };
  auto opt = std::make_shared<Options>();
  opt->plots.scripts = {"plot_sweep.py"};
  auto* cmd = app.add_subcommand("sweep", "One run per value of a scenario key (or a grid of two); writes DIR/sweep.csv, "
                                          "sweep.md and sweep.png");
  cmd->add_option("file", opt->file, "scenario file (TOML)")->required();
  cmd->add_option("--key", opt->key, "the key to sweep, e.g. reference.frequency_Hz")->required();
  cmd->add_option("--values", opt->values, "v1,v2,.. or start:stop:n or start:stop:n:log")->required();
  cmd->add_option("--key2", opt->key2, "a second key (grid)");
  cmd->add_option("--values2", opt->values2, "values of --key2");
  cmd->add_option("--set", opt->sets, "override a key for every run (repeatable)");
  cmd->add_option("--threads", opt->threads, "worker threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--out", opt->out, "output directory")->required();
  add_plot_options(*cmd, opt->plots);
  cmd->callback([&run, opt] {
    run = [opt] {
      results::check_output_dir(opt->out);  // bad --out: exit 2 before any run
      std::vector<scenario::Override> overrides;
      for (const auto& s : opt->sets) overrides.push_back(scenario::parse_override(s));
      const auto values = studies::parse_sweep_values(opt->values, "--values");
      std::vector<double> values2;
      if (opt->key2.empty() != opt->values2.empty()) throw scenario::ScenarioError("--key2 and --values2 go together");
      if (!opt->key2.empty()) values2 = studies::parse_sweep_values(opt->values2, "--values2");
      const unsigned threads = opt->threads > 0 ? opt->threads : std::max(1u, std::thread::hardware_concurrency());
      const studies::SweepResult r = studies::run_sweep(opt->file, overrides, opt->key, values, opt->key2, values2, threads);
      publish_results(opt->out, studies::sweep_files(r), opt->plots);
      std::size_t bad = 0, not_stable = 0;
      for (const auto& p : r.points) {
        bad += p.outcome != studies::DrawOutcome::Ok;
        not_stable += !p.check_verdict.empty() && p.check_verdict != "stable";
      }
      if (not_stable > 0) {  // as `ehs run` warns of its one design
        fmt::print(stderr, "ehs: warning: the pre-flight check finds {} of the {} designs not stable (sweep.csv, "
                   "check_verdict; see `ehs check`)\n", not_stable, r.points.size());
      }
      fmt::print("{}: {} runs of {}{}, {} diverged or refused -> {}\n", opt->file, r.points.size(), opt->key,
                 opt->key2.empty() ? "" : " x " + opt->key2, bad, opt->out);
      // A study in which no run completed has no result: exit 3, not 0 (README.md, exit codes).
      if (bad == r.points.size()) {
        fmt::print(stderr, "ehs: {}: no run of the sweep completed (see {}/sweep.md)\n", opt->file, opt->out);
        return kExitDiverged;
      }
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

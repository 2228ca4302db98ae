// SPDX-License-Identifier: BSD-3-Clause
// ehs run FILE [--set KEY=VALUE]... --out DIR
#include <fmt/format.h>

#include "commands.hpp"
#include "ehs/studies/design.hpp"
#include "ehs/results/publication.hpp"
#include "ehs/studies/runner.hpp"

namespace ehs::app {

void add_run_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string file, out;
    std::vector<std::string> sets;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("run", "Run one scenario; writes DIR/trace.csv, DIR/trace.columns.json, DIR/metrics.json, DIR/scenario.toml");
  cmd->add_option("file", opt->file, "scenario file (TOML)")->required();
  cmd->add_option("--set", opt->sets, "override a key, e.g. --set controller.k4=0 (repeatable)");
  cmd->add_option("--out", opt->out, "output directory (replaced as a whole on success; docs/outputs.md)")->required();
  cmd->callback([&run, opt] {
    run = [opt] {
      std::vector<scenario::Override> overrides;
      for (const auto& s : opt->sets) overrides.push_back(scenario::parse_override(s));
      const scenario::Scenario s = scenario::load_scenario(opt->file, overrides);
      results::check_output_dir(opt->out);  // bad --out: exit 2 before the run (after the scenario's own errors)
      studies::RunOptions options;
      options.exact_metrics_if_stopped = false;  // a stopped run exits 3 without its metrics
      options.format_trace_csv = true;           // overlaps the simulation (docs/outputs.md, "Speed")
      studies::RunOutcome o = studies::run_scenario(s, options);
      std::string warning;  // the pre-flight check's verdict (docs/design-tools.md)
      o.check_verdict = studies::run_check_verdict(s, o.result, warning);
      if (!warning.empty()) fmt::print(stderr, "ehs: warning: {}\n", warning);
      if (o.result.status == sim::RunStatus::Diverged) {
        fmt::print(stderr, "ehs: {}: {}\n", s.name, o.result.message);
        return kExitDiverged;
      }
      PlotOptions no_plots;
      no_plots.enabled = false;
      const auto m = o.metrics;
      const double wall_s = o.wall_time_s;
      auto files = studies::run_files(s, std::move(o));
      publish_results(opt->out, files, no_plots);
      fmt::print("{}: steady peak error {:.4g} um, peak {:.4g} um, max |u| {:.4g} mA ({:.3f} s wall) -> {}\n", s.name,
                 m.steady_peak_error_m * 1e6, m.peak_error_m * 1e6, m.max_abs_current_mA, wall_s, opt->out);
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

// SPDX-License-Identifier: BSD-3-Clause
// ehs compare FILE [--set KEY=VALUE]... [--controllers a,b,..] --out DIR: one sampled scenario run
// with each controller; writes DIR/comparison.md, DIR/comparison.json, DIR/comparison.png and one
// run directory per controller (with its position.png, like the paper's Figs. 7 and 8).
#include <fmt/format.h>

#include <algorithm>

#include "commands.hpp"
#include "ehs/results/publication.hpp"
#include "ehs/studies/compare.hpp"

namespace ehs::app {

void add_compare_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string file, out, controllers;
    std::vector<std::string> sets;
    PlotOptions plots;
  };
  auto opt = std::make_shared<Options>();
  opt->plots.scripts = {"plot_paper.py", "plot_compare.py"};
  auto* cmd = app.add_subcommand("compare", "Run one sampled scenario with several controllers; writes "
                                            "DIR/comparison.md, DIR/comparison.json and figures");
  cmd->add_option("file", opt->file, "scenario file (TOML), sim.mode = \"sampled\"")->required();
  cmd->add_option("--set", opt->sets, "override a key (repeatable)");
  cmd->add_option("--controllers", opt->controllers,
                  "comma-separated controller.type names (default: the scenario's compare.controllers, else "
                  "the registry's default list, " + scenario::default_comparison() + ")");
  cmd->add_option("--out", opt->out, "output directory (replaced as a whole on success)")->required();
  add_plot_options(*cmd, opt->plots);
  cmd->callback([&run, opt] {
    run = [opt] {
      std::vector<scenario::Override> overrides;
      for (const auto& s : opt->sets) overrides.push_back(scenario::parse_override(s));
      const scenario::Scenario s = scenario::load_scenario(opt->file, overrides);
      std::string list = opt->controllers;
      if (list.empty()) list = s.compare.controllers.empty() ? scenario::default_comparison() : s.compare.controllers;
      std::vector<std::string> types;
      try {
        types = scenario::parse_controller_list(list);
      } catch (const scenario::ScenarioError& e) {
        throw scenario::ScenarioError(std::string("--controllers: ") + e.what());
      }
      results::check_output_dir(opt->out);  // bad --out: exit 2 before the run (after the scenario's own errors)
      const auto runs = studies::compare_controllers(s, types);
      for (const auto& r : runs) {
        const auto& m = r.metrics;
        fmt::print("{:<20} peak {:8.4f} mm  steady peak {:8.4f} mm  lag {:7.2f} ms  peak current {:6.2f} mA  "
                   "current TV {:9.0f} mA{}\n",
                   r.scenario.controller.type, m.peak_error_m * 1e3,
                   m.steady_peak_error_m * 1e3, m.phase_lag_s * 1e3, m.peak_current_mA, m.current_total_variation_mA,
                   m.completed ? "" : "  (stopped: " + m.message + ")");
      }
      publish_results(opt->out, studies::comparison_files(s, runs), opt->plots);
      fmt::print("wrote {} (comparison.md, comparison.json, figures, one directory per controller)\n", opt->out);
      // A comparison in which no controller finished the run is a run that went badly.
      const bool any = std::any_of(runs.begin(), runs.end(), [](const auto& r) { return r.metrics.completed; });
      if (!any) {
        fmt::print(stderr, "ehs: {}: every controller stopped before the end of the run (see comparison.md)\n", s.name);
        return kExitDiverged;
      }
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

// SPDX-License-Identifier: BSD-3-Clause
// ehs effects FILE [--set KEY=VALUE]... [--controllers a,b,..] --out DIR: the scenario's
// controllers on the two-chamber plant, each effect of a real axis switched on alone, then all of
// them (studies/effects.hpp, docs/fidelity.md); writes DIR/effects.md, effects.csv, effects.json and
// the figure effects.{png,pdf,svg}.
#include <fmt/format.h>

#include <algorithm>
#include <cstdio>

#include "commands.hpp"
#include "ehs/scenario/controllers.hpp"
#include "ehs/studies/effects.hpp"
#include "ehs/results/publication.hpp"

namespace ehs::app {

void add_effects_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string file, out, controllers = "proposed,backstepping_1khz,ladrc";
    std::vector<std::string> sets;
    PlotOptions plots;
  };
  auto opt = std::make_shared<Options>();
  opt->plots.scripts = {"plot_effects.py"};
  auto* cmd = app.add_subcommand("effects", "Which effects of a real axis matter: the controllers on the two-chamber "
                                            "plant with each effect alone and all together (docs/fidelity.md)");
  cmd->add_option("file", opt->file, "scenario file (TOML), sim.mode = \"sampled\"")->required();
  cmd->add_option("--set", opt->sets, "override a key (repeatable), before the base and each effect");
  cmd->add_option("--controllers", opt->controllers, "comma-separated controller.type names")
      ->capture_default_str();
  cmd->add_option("--out", opt->out, "output directory (replaced as a whole on success)")->required();
  add_plot_options(*cmd, opt->plots);
  cmd->callback([&run, opt] {
    run = [opt] {
      std::vector<scenario::Override> overrides;
      for (const auto& s : opt->sets) overrides.push_back(scenario::parse_override(s));
      std::vector<std::string> types;
      try {
        types = scenario::parse_controller_list(opt->controllers);
      } catch (const scenario::ScenarioError& e) {
        throw scenario::ScenarioError(std::string("--controllers: ") + e.what());
      }
      results::check_output_dir(opt->out);  // bad --out: exit 2 before any run
      const studies::EffectsResult r = studies::run_effects(opt->file, overrides, types, [](std::size_t done, std::size_t total) {
        std::fprintf(stderr, "\rehs effects: %zu of %zu runs", done, total);
        if (done == total) std::fputc('\n', stderr);
      });
      fmt::print("{:<22}", "effect [steady peak um]");
      for (const auto& c : types) fmt::print(" {:>18}", c);
      fmt::print("\n");
      bool base_ok = true, any_ok = false;
      for (const auto& row : r.rows) {
        fmt::print("{:<22}", row.effect.name);
        for (const auto& run : row.runs) {
          const auto& m = run.metrics;
          fmt::print(" {:>18}", m.completed ? fmt::format("{:.4g}", m.steady_peak_error_m * 1e6) : "stopped");
          any_ok = any_ok || m.completed;
          if (&row == &r.rows.front()) base_ok = base_ok && m.completed;
        }
        fmt::print("\n");
      }
      publish_results(opt->out, studies::effects_files(r), opt->plots);
      fmt::print("wrote {} (effects.md, effects.csv, effects.json, figure)\n", opt->out);
      if (!base_ok || !any_ok) {
        fmt::print(stderr, "ehs: {}: {} (see effects.md)\n", opt->file,
                   any_ok ? "a controller stopped on the base plant, before any effect" : "every run stopped");
        return kExitDiverged;
      }
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

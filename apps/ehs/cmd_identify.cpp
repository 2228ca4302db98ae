// SPDX-License-Identifier: BSD-3-Clause
// ehs identify LOG.csv --scenario FILE --out DIR [--set KEY=VALUE]... [--segment-s S] [--sigmas N]:
// a grey-box fit of the identifiable groups of model (6) to an excitation log (docs/identification.md).
// Writes, atomically (staged beside DIR, plotted, swapped in as a whole): identified.toml (the
// scenario with the estimated plant and a [montecarlo] box of +-N standard errors), fit.json,
// fit.csv and fit.png (scripts/plot_identify.py; --no-plots skips it).
// A bad log (missing column, NaN, time not increasing, too short, a group not excited): exit 2,
// naming the line and column or the group and why.
#include <fmt/format.h>

#include "commands.hpp"
#include "ehs/identify/identify.hpp"
#include "ehs/results/publication.hpp"

namespace ehs::app {

void add_identify_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string log, scenario, out;
    std::vector<std::string> sets;
    identify::FitOptions fit;
    double sigmas = 3.0;
    PlotOptions plots;
  };
  auto opt = std::make_shared<Options>();
  opt->plots.scripts = {"plot_identify.py"};
  auto* cmd = app.add_subcommand("identify",
                                 "Fit the identifiable groups of model (6) to an excitation log; writes "
                                 "DIR/identified.toml, fit.json, fit.csv");
  cmd->add_option("log", opt->log, "log CSV: time_s, current_mA, position_m [, load_pressure_Pa]")
      ->required();
  cmd->add_option("--scenario", opt->scenario,
                  "scenario of the axis: A_p, P_s, friction and the nominal plant")
      ->required();
  cmd->add_option("--out", opt->out, "output directory")->required();
  cmd->add_option("--set", opt->sets, "override a scenario key (repeatable)");
  cmd->add_option("--segment-s", opt->fit.segment_s, "multiple-shooting segment length [s]")
      ->capture_default_str();
  cmd->add_option("--max-relative-std-error", opt->fit.max_relative_std_error,
                  "refuse a group determined less well than this (relative standard error)")
      ->capture_default_str();
  cmd->add_option("--sigmas", opt->sigmas, "half-width of the [montecarlo] box in standard errors")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 100.0));
  add_plot_options(*cmd, opt->plots);
  cmd->callback([&run, opt] {
    run = [opt] {
      results::check_output_dir(opt->out);
      std::vector<scenario::Override> overrides;
      for (const auto& s : opt->sets) overrides.push_back(scenario::parse_override(s));
      const scenario::Scenario s = scenario::load_scenario(opt->scenario, overrides);
      try {
        const identify::AxisLog log = identify::read_axis_log(opt->log);
        const identify::Identification id = identify::identify_axis(log, s, opt->fit, opt->log);
        publish_results(opt->out, identify::identification_files(id, log, opt->sigmas), opt->plots);
        fmt::print("{}: {} rows, {} segments, {} iterations, {:.2f} s; position residual rms {:.3g} um",
                   opt->log, log.size(), id.fit.segments, id.fit.iterations, id.fit.solve_time_s,
                   id.fit.position.rms * 1e6);
        if (id.fit.pressure.samples > 0)
          fmt::print(", pressure residual rms {:.3g} kPa", id.fit.pressure.rms * 1e-3);
        fmt::print("\n");
        for (const auto& g : id.fit.groups) {
          fmt::print("  {:4} = {:.6g} {} +- {:.3g} % (1 sigma)\n", g.name, g.value, g.unit,
                     100.0 * g.rel_std_error);
        }
        fmt::print("-> {}\n", opt->out);
      } catch (const identify::IdentifyError& e) {
        throw scenario::ScenarioError(e.what());  // bad input: exit 2
      }
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

// SPDX-License-Identifier: BSD-3-Clause
// ehs recovery FILE --out DIR [--draws N] [--seed S] [--relative R] [--position-noise-m X]
//               [--pressure-noise-Pa P] [--set KEY=VALUE]...: the recovery study of the
// identification (docs/identification.md): N seeded true plants within +-R of the scenario's
// nominal, the [excitation] experiment on each, `ehs identify`'s fit of each log. Writes,
// atomically, recovery.md (the per-group table: median and worst relative error, 95 % coverage)
// and recovery.csv (one row per draw and group).
#include <fmt/format.h>

#include "commands.hpp"
#include "ehs/identify/recovery.hpp"
#include "ehs/results/publication.hpp"

namespace ehs::app {

void add_recovery_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string file, out;
    std::vector<std::string> sets;
    identify::RecoveryOptions r;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("recovery",
                                 "Recovery study of ehs identify on seeded simulated plants; writes "
                                 "DIR/recovery.md and recovery.csv");
  cmd->add_option("file", opt->file, "scenario file (TOML) with an optional [excitation] table")->required();
  cmd->add_option("--out", opt->out, "output directory")->required();
  cmd->add_option("--draws", opt->r.draws, "number of true plants drawn")
      ->capture_default_str()
      ->check(CLI::Range(1, 10000));
  cmd->add_option("--seed", opt->r.seed, "seed: draw i depends only on (seed, i)")->capture_default_str();
  cmd->add_option("--relative", opt->r.relative, "half-width of the uniform draw of each plant parameter")
      ->capture_default_str()
      ->check(CLI::Range(0.0, 0.9));
  cmd->add_option("--position-noise-m", opt->r.position_noise_m, "position noise before the ADC [m]")
      ->capture_default_str();
  cmd->add_option("--pressure-noise-Pa", opt->r.pressure_noise_Pa, "load-pressure noise [Pa]")
      ->capture_default_str();
  cmd->add_option("--set", opt->sets, "override a key, excitation.* or a scenario key (repeatable)");
  cmd->callback([&run, opt] {
    run = [opt] {
      results::check_output_dir(opt->out);
      std::vector<scenario::Override> all, scenario_sets;
      for (const auto& s : opt->sets) all.push_back(scenario::parse_override(s));
      opt->r.excitation = identify::load_excitation(opt->file, all, scenario_sets);
      const scenario::Scenario s = scenario::load_scenario(opt->file, scenario_sets);
      const identify::RecoveryStudy study = identify::run_recovery_study(s, opt->r);
      const std::string md = identify::recovery_markdown(study);
      results::publish_directory(opt->out, {results::OutputFile("recovery.md", md),
                                       results::OutputFile("recovery.csv", identify::recovery_csv(study))});
      fmt::print("{}-> {}\n", md, opt->out);
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

// SPDX-License-Identifier: BSD-3-Clause
// ehs replay LOG.csv --scenario FILE --out DIR [--column NAME=HEADER]... [--set KEY=VALUE]... [--adc]
//            [--nominal-times]
//
// Runs the scenario's sampled controller (make_controller: the same construction as `ehs run`)
// over a logged sequence of samples, row by row, as the real-time task would have run it, and
// writes, atomically (results::publish_directory: staged beside DIR, swapped in as a whole):
//   replay.csv           t, setpoint, position, command, status (+ logged_command, difference)
//   replay.columns.json  the unit and meaning of every column
//   summary.json         rows, time span, columns used, status counts, command differences
//
// The log's columns, the bad-log rules, --adc and --nominal-times: studies/replay.hpp. Both flags
// together make the replay of an `ehs run` trace (every sample written) reproduce its command u
// to the 10 digits it was printed with (tests/cli/cli_replay_test.py).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <string>
#include <vector>

#include "commands.hpp"
#include "ehs/results/publication.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/studies/replay.hpp"

namespace ehs::app {

void add_replay_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string log, scenario, out;
    std::vector<std::string> sets, columns;
    bool adc = false, nominal_times = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "replay", "Run a scenario's controller over a logged sequence; writes DIR/replay.csv, DIR/replay.columns.json, "
                "DIR/summary.json");
  std::vector<std::string> described;
  for (const auto& c : studies::replay_columns()) described.push_back(c.name + (c.required ? " (required)" : ""));
  cmd->add_option("log", opt->log,
                  fmt::format("log CSV with the columns {} (setpoint_m absent: the built-in reference; its "
                              "derivatives absent: the cubic fit, or the shaper at a finite reference.shaper_bandwidth_rad_s)",
                              fmt::join(described, ", ")))
      ->required();
  cmd->add_option("--scenario", opt->scenario, "scenario file (TOML) whose controller is replayed")->required();
  cmd->add_option("--out", opt->out, "output directory (replaced as a whole on success; docs/outputs.md)")->required();
  cmd->add_option("--column", opt->columns, "the log's header for a column, NAME=HEADER, e.g. time_s=t (repeatable)");
  cmd->add_option("--set", opt->sets, "override a scenario key (repeatable)");
  cmd->add_flag("--nominal-times", opt->nominal_times,
                "take each time stamp as the nearest sample instant k Ts of the controller");
  cmd->add_flag("--adc", opt->adc, "pass the logged position through the scenario's position ADC (no noise) first");
  cmd->callback([&run, opt] {
    run = [opt] {
      studies::ReplayOptions o;
      o.adc = opt->adc;
      o.nominal_times = opt->nominal_times;
      for (const std::string& c : opt->columns) studies::add_column_rename(o, c);
      std::vector<scenario::Override> overrides;
      for (const auto& s : opt->sets) overrides.push_back(scenario::parse_override(s));
      const scenario::Scenario s = scenario::load_scenario(opt->scenario, overrides);
      results::check_output_dir(opt->out);
      studies::ReplayResult r = studies::run_replay(s, opt->log, o);
      results::publish_directory(opt->out, r.files);
      fmt::print("{}: replayed {} rows of {}{} -> {}\n", s.name, r.rows, opt->log,
                 r.logged_command ? fmt::format(", max |command - logged| {:.3g} mA", r.max_abs_difference_mA) : "",
                 opt->out);
      // A replay in which the controller took no sample, or gave a non-finite output, went badly:
      // exit 3 (README.md, exit codes); the result is written for the diagnosis.
      if (r.accepted == 0) {
        fmt::print(stderr, "ehs: replay of {}: the controller rejected every sample (status counts in {}/summary.json)\n",
                   opt->log, opt->out);
        return kExitDiverged;
      }
      if (r.non_finite > 0) {
        fmt::print(stderr, "ehs: replay of {}: {} rows with a non-finite setpoint or command\n", opt->log, r.non_finite);
        return kExitDiverged;
      }
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

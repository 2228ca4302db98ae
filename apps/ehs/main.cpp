// SPDX-License-Identifier: BSD-3-Clause
// ehs: the command-line tool. See `ehs --help` and README.md.
#include <fmt/format.h>

#include <fmt/ranges.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>
#include <unistd.h>

#include "commands.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/version.hpp"

namespace ehs::app {

std::string data_dir(const std::string& sub) {
  namespace fs = std::filesystem;
  // Installed layout first (<prefix>/bin/ehs -> <prefix>/share/ehs/<sub>), then the source tree.
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = exe.parent_path().parent_path() / "share" / "ehs" / sub;
    if (fs::exists(installed)) return installed.string();
  }
  return (fs::path(EHS_SOURCE_DIR) / sub).string();
}

namespace {

// Empty if `first` (argv[1]) is a command or an option of the top level; else the message.
std::string unknown_command_message(const CLI::App& app, const std::string& first) {
  std::vector<std::string> names;
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    if (sub->get_name() == first) return {};
    names.push_back(sub->get_name());
  }
  if (first == "--help" || first == "-h" || first == "--version") return {};
  const auto [best, best_d] = ehs::scenario::nearest_name(first, names);
  const bool option = !first.empty() && first[0] == '-';
  std::string msg = fmt::format("unknown {} '{}'", option ? "option" : "command", first);
  if (!option && best_d <= 2) msg += fmt::format("; did you mean '{}'?", best);
  return msg + fmt::format(" (commands: {})", fmt::join(names, ", "));
}

}  // namespace
}  // namespace ehs::app

int main(int argc, char** argv) {
  using namespace ehs::app;
  // Progress lines appear as they are printed, also through a pipe, and before the output of
  // child processes (the plotting) that share stdout.
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  CLI::App app{"ehs: position control of electro-hydraulic servo actuators (HGESO + nonlinear-gain backstepping)"};
  app.set_version_flag("--version", std::string(EHS_VERSION_STRING));
  app.require_subcommand(1);
  Runner run;
  add_run_command(app, run);
  add_reproduce_command(app, run);
  add_keys_command(app, run);
  add_compare_command(app, run);
  add_check_command(app, run);
  add_montecarlo_command(app, run);
  add_tune_command(app, run);
  add_sweep_command(app, run);
  add_replay_command(app, run);
  add_export_command(app, run);
  add_effects_command(app, run);
  add_excite_command(app, run);
  add_identify_command(app, run);
  add_recovery_command(app, run);
  // CLI11 reports a mistyped command as "A subcommand is required": name it instead.
  if (argc > 1) {
    if (const std::string bad = unknown_command_message(app, argv[1]); !bad.empty()) {
      fmt::print(stderr, "ehs: error: {}\nRun with --help for more information.\n", bad);
      return kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  try {
    return run();
  } catch (const ehs::scenario::ScenarioError& e) {
    fmt::print(stderr, "ehs: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ehs: error: {}\n", e.what());
    return kExitError;
  }
}

// ehs: the command-line tool. See `ehs --help` and README.md.
#include <fmt/format.h>

#include <filesystem>
#include <unistd.h>

#include "commands.hpp"
#include "ehs/io/scenario.hpp"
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

}  // namespace ehs::app

int main(int argc, char** argv) {
  using namespace ehs::app;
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
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kExitOk : kExitBadInput;
  }
  try {
    return run();
  } catch (const ehs::io::ScenarioError& e) {
    fmt::print(stderr, "ehs: error: {}\n", e.what());
    return kExitBadInput;
  } catch (const std::exception& e) {
    fmt::print(stderr, "ehs: error: {}\n", e.what());
    return kExitError;
  }
}

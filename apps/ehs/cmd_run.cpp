// ehs run FILE [--set KEY=VALUE]... --out DIR
#include <fmt/format.h>

#include "commands.hpp"
#include "ehs/io/design.hpp"
#include "ehs/io/runner.hpp"

namespace ehs::app {

void add_run_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string file, out;
    std::vector<std::string> sets;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand("run", "Run one scenario; writes DIR/trace.csv, DIR/metrics.json, DIR/scenario.toml");
  cmd->add_option("file", opt->file, "scenario file (TOML)")->required();
  cmd->add_option("--set", opt->sets, "override a key, e.g. --set controller.k4=0 (repeatable)");
  cmd->add_option("--out", opt->out, "output directory")->required();
  cmd->callback([&run, opt] {
    run = [opt] {
      std::vector<io::Override> overrides;
      for (const auto& s : opt->sets) overrides.push_back(io::parse_override(s));
      const io::Scenario s = io::load_scenario(opt->file, overrides);
      const io::RunOutcome o = io::run_scenario(s);
      std::string warning;  // the pre-flight check's verdict (docs/design-tools.md)
      const std::string verdict = io::run_check_verdict(s, o.result, warning);
      if (!warning.empty()) fmt::print(stderr, "ehs: warning: {}\n", warning);
      if (o.result.status == sim::RunStatus::Diverged) {
        fmt::print(stderr, "ehs: {}: {}\n", s.name, o.result.message);
        return kExitDiverged;
      }
      auto files = io::run_files(s, o);
      io::add_check_verdict(files, verdict);
      io::write_outputs_atomically(opt->out, files);
      fmt::print("{}: steady peak error {:.4g} um, peak {:.4g} um, max |u| {:.4g} mA ({:.3f} s wall) -> {}\n", s.name,
                 o.metrics.steady_peak_error_m * 1e6, o.metrics.peak_error_m * 1e6, o.metrics.max_abs_current_mA,
                 o.wall_time_s, opt->out);
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

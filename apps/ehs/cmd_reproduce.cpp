// ehs reproduce --out DIR: runs every scenario of scenarios/paper/, plots figures like the
// paper's with matplotlib, and writes DIR/summary.md. DIR is replaced as a whole, and only when
// everything succeeded: a failed reproduction leaves an existing DIR untouched.
#include <fmt/format.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "commands.hpp"
#include "ehs/io/runner.hpp"

namespace ehs::app {
namespace fs = std::filesystem;

namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string summary_markdown(const std::vector<std::pair<io::Scenario, io::RunOutcome>>& runs) {
  std::string md =
      "# ehs reproduce: summary\n\n"
      "Steady = second half of the run. Errors are max |x1 - x1d| (peak) and RMS. Uncertainty pattern and load:\n"
      "NOTES item 5 (m +20 %, k -20 %, b -20 %, beta_e -20 %, Vt +20 %, Cd -20 %, w -20 %; F_L = 1000 N).\n\n"
      "| scenario | description | steady peak error [um] | peak error [um] | steady RMS [um] | max abs current [mA] | "
      "wall time [ms] |\n|---|---|---|---|---|---|---|\n";
  for (const auto& [s, o] : runs) {
    md += fmt::format("| {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.2f} | {:.1f} |\n", s.name, s.description,
                      o.metrics.steady_peak_error_m * 1e6, o.metrics.peak_error_m * 1e6,
                      o.metrics.steady_rms_error_m * 1e6, o.metrics.max_abs_current_mA, o.wall_time_s * 1e3);
  }
  md += "\nFigures: `<scenario>/position.png` (position and reference, error, current; Figs. 1, 3, 4) and\n"
        "`<scenario>/estimates.png` (estimated against true z1..z4; Figs. 2, 5). Each run directory also holds\n"
        "trace.csv, metrics.json and the resolved scenario.toml that reproduces it with `ehs run`.\n";
  return md;
}

}  // namespace

void add_reproduce_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string out, scenarios, python = "/usr/bin/python3";
    bool no_plots = false;
  };
  auto opt = std::make_shared<Options>();
  opt->scenarios = data_dir("scenarios/paper");
  auto* cmd = app.add_subcommand("reproduce", "Run the paper's scenarios, plot their figures, write DIR/summary.md");
  cmd->add_option("--out", opt->out, "results directory (replaced as a whole on success)")->required();
  cmd->add_option("--scenarios", opt->scenarios, "directory of scenario files")->capture_default_str();
  cmd->add_option("--python", opt->python, "Python interpreter with matplotlib")->capture_default_str();
  cmd->add_flag("--no-plots", opt->no_plots, "skip the figures");
  cmd->callback([&run, opt] {
    run = [opt] {
      std::vector<fs::path> files;
      if (!fs::is_directory(opt->scenarios)) {
        throw io::ScenarioError("--scenarios " + opt->scenarios + ": not a directory");
      }
      for (const auto& e : fs::directory_iterator(opt->scenarios)) {
        if (e.path().extension() == ".toml") files.push_back(e.path());
      }
      std::sort(files.begin(), files.end());
      if (files.empty()) throw io::ScenarioError("--scenarios " + opt->scenarios + ": no .toml files");
      std::vector<std::pair<io::Scenario, io::RunOutcome>> runs;
      std::vector<io::OutputFile> out;
      for (const auto& f : files) {
        io::Scenario s = io::load_scenario(f.string());
        io::RunOutcome o = io::run_scenario(s);
        if (o.result.status == sim::RunStatus::Diverged) {
          fmt::print(stderr, "ehs: {}: {}\n", s.name, o.result.message);
          return kExitDiverged;
        }
        fmt::print("{:<24} steady peak error {:9.3f} um  max |u| {:6.2f} mA  ({:.0f} ms)\n", s.name,
                   o.metrics.steady_peak_error_m * 1e6, o.metrics.max_abs_current_mA, o.wall_time_s * 1e3);
        for (auto& file : io::run_files(s, o, s.name + "/")) out.push_back(std::move(file));
        runs.emplace_back(std::move(s), std::move(o));
      }
      out.push_back({"summary.md", summary_markdown(runs)});
      const std::string staged = io::make_staging_dir(opt->out);
      try {
        io::write_outputs_atomically(staged, out);
        if (!opt->no_plots) {
          const std::string script = data_dir("scripts") + "/plot_paper.py";
          const std::string cmdline = shell_quote(opt->python) + " " + shell_quote(script) + " " + shell_quote(staged);
          if (std::system(cmdline.c_str()) != 0) {
            throw std::runtime_error("plotting failed: " + cmdline);
          }
        }
        io::replace_directory(staged, opt->out);
      } catch (...) {
        std::error_code ec;
        fs::remove_all(staged, ec);
        throw;
      }
      fmt::print("wrote {} (summary.md, figures, one directory per scenario)\n", opt->out);
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

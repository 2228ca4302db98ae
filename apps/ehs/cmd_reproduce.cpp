// ehs reproduce --out DIR: runs every scenario of scenarios/paper/ (a scenario with
// compare.controllers as a comparison of those controllers), plots figures like the paper's with
// matplotlib, and writes DIR/summary.md. DIR is replaced as a whole, and only when everything
// succeeded: a failed reproduction leaves an existing DIR untouched.
#include <fmt/format.h>

#include <algorithm>
#include <filesystem>

#include "commands.hpp"
#include "ehs/io/compare.hpp"
#include "ehs/io/runner.hpp"

namespace ehs::app {
namespace fs = std::filesystem;

namespace {

struct SummaryRow {
  std::string name, description;
  analysis::TrackingMetrics metrics;
  double wall_time_s = 0;
};

std::string summary_markdown(const std::vector<SummaryRow>& rows, const std::vector<std::string>& comparisons) {
  std::string md =
      "# ehs reproduce: summary\n\n"
      "Steady = second half of the run. Errors are max |x1 - x1d| (peak) and RMS. Uncertainty pattern and load:\n"
      "NOTES item 5 (m +20 %, k -20 %, b -20 %, beta_e -20 %, Vt +20 %, Cd -20 %, w -20 %; F_L = 1000 N).\n\n"
      "| scenario | description | steady peak error [um] | peak error [um] | steady RMS [um] | max abs current [mA] | "
      "wall time [ms] |\n|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    md += fmt::format("| {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.2f} | {:.1f} |\n", r.name, r.description,
                      r.metrics.steady_peak_error_m * 1e6, r.metrics.peak_error_m * 1e6,
                      r.metrics.steady_rms_error_m * 1e6, r.metrics.max_abs_current_mA, r.wall_time_s * 1e3);
  }
  md += "\nFigures: `<scenario>/position.png` (position and reference, error, current; Figs. 1, 3, 4) and\n"
        "`<scenario>/estimates.png` (estimated against true z1..z4; Figs. 2, 5). Each run directory also holds\n"
        "trace.csv, metrics.json and the resolved scenario.toml that reproduces it with `ehs run`.\n";
  for (const auto& c : comparisons) {
    md += fmt::format("\nComparison `{0}` (Table II, Figs. 7-9): `{0}/comparison.md`, `{0}/comparison.json`,\n"
                      "`{0}/comparison.png` and one run directory per controller (`{0}/<controller>/position.png`).\n",
                      c);
  }
  return md;
}

}  // namespace

void add_reproduce_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string out, scenarios;
    PlotOptions plots;
  };
  auto opt = std::make_shared<Options>();
  opt->scenarios = data_dir("scenarios/paper");
  opt->plots.scripts = {"plot_paper.py", "plot_compare.py"};
  auto* cmd = app.add_subcommand("reproduce", "Run the paper's scenarios, plot their figures, write DIR/summary.md");
  cmd->add_option("--out", opt->out, "results directory (replaced as a whole on success)")->required();
  cmd->add_option("--scenarios", opt->scenarios, "directory of scenario files")->capture_default_str();
  add_plot_options(*cmd, opt->plots);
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
      std::vector<SummaryRow> rows;
      std::vector<std::string> comparisons;
      std::vector<io::OutputFile> out;
      for (const auto& f : files) {
        const io::Scenario s = io::load_scenario(f.string());
        if (!s.compare.controllers.empty()) {
          const auto runs = io::compare_controllers(s, io::parse_controller_list(s.compare.controllers));
          for (const auto& r : runs) {
            const std::string& c = r.scenario.controller.type;
            fmt::print("{:<24} {:<18} steady peak error {:9.3f} um  max |u| {:6.2f} mA{}\n", s.name, c,
                       r.outcome.metrics.steady_peak_error_m * 1e6, r.outcome.metrics.max_abs_current_mA,
                       r.metrics.completed ? "" : "  (stopped: " + r.metrics.message + ")");
            rows.push_back({s.name + "/" + c, s.description, r.outcome.metrics, r.outcome.wall_time_s});
          }
          for (auto& file : io::comparison_files(s, runs, s.name + "/")) out.push_back(std::move(file));
          comparisons.push_back(s.name);
          continue;
        }
        const io::RunOutcome o = io::run_scenario(s);
        if (o.result.status == sim::RunStatus::Diverged) {
          fmt::print(stderr, "ehs: {}: {}\n", s.name, o.result.message);
          return kExitDiverged;
        }
        fmt::print("{:<24} steady peak error {:9.3f} um  max |u| {:6.2f} mA  ({:.0f} ms)\n", s.name,
                   o.metrics.steady_peak_error_m * 1e6, o.metrics.max_abs_current_mA, o.wall_time_s * 1e3);
        for (auto& file : io::run_files(s, o, s.name + "/")) out.push_back(std::move(file));
        rows.push_back({s.name, s.description, o.metrics, o.wall_time_s});
      }
      out.push_back({"summary.md", summary_markdown(rows, comparisons)});
      publish_results(opt->out, out, opt->plots);
      fmt::print("wrote {} (summary.md, figures, one directory per scenario)\n", opt->out);
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

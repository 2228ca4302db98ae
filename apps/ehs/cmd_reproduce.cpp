// SPDX-License-Identifier: BSD-3-Clause
// ehs reproduce --out DIR: runs every scenario of scenarios/paper/ (a scenario with
// compare.controllers as a comparison of those controllers), plots figures like the paper's with
// the ehs.plot package (PNG, PDF, SVG; docs/figures.md), and writes DIR/summary.md with the
// paper's value and the target beside each result. DIR is replaced as a whole, and only when
// everything succeeded (every run and every figure): a failed reproduction leaves an existing DIR
// untouched, exit 3 for a diverged run, 1 for a failed figure, 2 for bad input.
// Order: every scenario is loaded and checked first; then each scenario is run and its files
// written into the staging directory; then one plotting process (scripts/plot_results.py on the
// staging directory, its figures drawn by a process pool: python/ehs/plot/_tree.py).
// Progress goes to stdout one line per step (each scenario as it starts and ends, with its time;
// then the plotting process's "plotting N figures" and one line per figure), flushed line by line
// (main.cpp makes stdout line-buffered), so it reads the same on a terminal and through a pipe.
#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string_view>

#include "commands.hpp"
#include "ehs/studies/compare.hpp"
#include "ehs/results/publication.hpp"
#include "ehs/studies/runner.hpp"

namespace ehs::app {
namespace fs = std::filesystem;

namespace {

struct SummaryRow {
  std::string name, description;
  analysis::TrackingMetrics metrics;
  double wall_time_s = 0;
};

/// What the paper reports for a row of summary.md, and the target this reproduction aims at.
/// Sources: the paper's text and Table II; the targets are the ones docs/figures.md lists (with
/// where each comes from); tests/cli/cli_test.py checks the bounds.
struct PaperValue {
  std::string_view row;  ///< "scenario" or "scenario/controller"
  std::string_view paper, target;
};

constexpr PaperValue kPaperValues[] = {
    {"fig1_sine", "Figs. 1-2 (figure only, no number)", "steady peak 2.6 um (independent reproduction); <= 5 um"},
    {"fig3_fast_sine", "steady error < 0.1 % of 20 mm = 20 um (Fig. 3)", "steady peak 15 um (independent reproduction); < 20 um"},
    {"fig4_step", "Figs. 4-5 (figure only, no number)", "-"},
    {"experiment_1khz", "experiment on this reference: peak 0.39 mm (Table II), < 2 % of 20 mm", "steady peak < 25 um"},
    {"experiment_1khz_fast", "no experiment on this reference (0.39 mm on the slow one)", "steady peak < 200 um"},
    {"table2/proposed", "experiment: peak 0.39 mm, phase lag 0.13 s (Table II)", "peak below (72)'s"},
    {"table2/backstepping", "experiment: peak 1.11 mm, phase lag 0.17 s (Table II)", "- (baseline)"},
};

const PaperValue* paper_value(std::string_view row) {
  for (const auto& p : kPaperValues) {
    if (p.row == row) return &p;
  }
  return nullptr;
}

std::string summary_markdown(const std::vector<SummaryRow>& rows, const std::vector<std::string>& comparisons) {
  std::string md =
      "# ehs reproduce: summary\n\n"
      "Steady = second half of the run. Errors are max |x1 - x1d| (peak) and RMS. Uncertainty pattern and load:\n"
      "m +20 %, k -20 %, b -20 %, beta_e -20 %, Vt +20 %, Cd -20 %, w -20 % on the simulated plant; F_L = 1000 N\n"
      "(docs/paper-deviations.md item 5). Paper: what the paper reports for the run; target: what this reproduction\n"
      "aims at (where each comes from: docs/figures.md). Peak from: \"start-up\" where the peak error over the run\n"
      "exceeds the steady peak, so it lies in the first half (for the paper's scenarios the first milliseconds, when the\n"
      "1000 N load acts on the axis at rest before the loop has reacted: the same for every scenario that starts so;\n"
      "docs/figures.md), else \"steady\".\n\n"
      "| scenario | steady peak error [um] | peak error [um] | paper | target | steady RMS [um] | max abs current [mA] | "
      "wall time [ms] | peak from |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& r : rows) {
    const PaperValue* p = paper_value(r.name);
    const bool startup = r.metrics.peak_error_m > r.metrics.steady_peak_error_m;
    md += fmt::format("| {} | {:.3f} | {:.3f} | {} | {} | {:.3f} | {:.2f} | {:.1f} | {} |\n", r.name,
                      r.metrics.steady_peak_error_m * 1e6, r.metrics.peak_error_m * 1e6, p ? p->paper : "-",
                      p ? p->target : "-", r.metrics.steady_rms_error_m * 1e6, r.metrics.max_abs_current_mA,
                      r.wall_time_s * 1e3, startup ? "start-up" : "steady");
  }
  md += "\nScenarios:\n\n";
  std::string last;
  for (const auto& r : rows) {
    const std::string base = r.name.substr(0, r.name.find('/'));
    if (base == last) continue;
    last = base;
    md += fmt::format("- `{}`: {}\n", base, r.description);
  }
  md += "\nFigures (each as .png, .pdf and .svg; panels explained in docs/figures.md): `<scenario>/position`\n"
        "(position and reference, error and current, the start-up in panels of its own; Figs. 1, 3, 4, 7, 8) and\n"
        "`<scenario>/estimates` (true and estimated z1..z4, the estimation errors, and for sampled runs what a rig\n"
        "measures; Figs. 2, 5, 9). Each run directory also holds trace.csv, metrics.json and the resolved\n"
        "scenario.toml that reproduces it with `ehs run`.\n";
  for (const auto& c : comparisons) {
    md += fmt::format("\nComparison `{0}` (Table II, Figs. 7-9): `{0}/comparison.md`, `{0}/comparison.json`,\n"
                      "`{0}/comparison` (error and current of every controller, one row each) and one run directory\n"
                      "per controller (`{0}/<controller>/position`).\n",
                      c);
  }
  return md;
}

// A scenario of the reproduction: a single run, or a comparison of controllers.
struct Item {
  scenario::Scenario s;
  std::vector<std::string> types;  ///< compare.controllers, parsed; empty: a single run
};

/// Every scenario of the directory, loaded and checked first: bad input stops the reproduction
/// before anything runs or is written.
std::vector<Item> load_items(const std::string& dir) {
  std::vector<fs::path> files;
  if (!fs::is_directory(dir)) throw scenario::ScenarioError("--scenarios " + dir + ": not a directory");
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".toml") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw scenario::ScenarioError("--scenarios " + dir + ": no .toml files");
  std::vector<Item> items;
  for (const auto& f : files) {
    Item it{scenario::load_scenario(f.string()), {}};
    if (!it.s.compare.controllers.empty()) it.types = scenario::parse_controller_list(it.s.compare.controllers);
    items.push_back(std::move(it));
  }
  return items;
}

/// Runs one item (printing its lines); its files, or nothing if a single run diverged.
std::optional<std::vector<results::OutputFile>> reproduce_item(const Item& item, const std::string& step,
                                                               std::vector<SummaryRow>& rows,
                                                               std::vector<std::string>& comparisons) {
  const scenario::Scenario& s = item.s;
  if (!item.types.empty()) {
    fmt::print("{} {}: comparing {} controllers ({})\n", step, s.name, item.types.size(), s.compare.controllers);
    const auto runs = studies::compare_controllers(s, item.types);
    for (const auto& r : runs) {
      const std::string& c = r.scenario.controller.type;
      fmt::print("      {:<18} steady peak error {:9.3f} um  max |u| {:6.2f} mA  ({:.0f} ms){}\n", c,
                 r.outcome.metrics.steady_peak_error_m * 1e6, r.outcome.metrics.max_abs_current_mA,
                 r.outcome.wall_time_s * 1e3, r.metrics.completed ? "" : "  (stopped: " + r.metrics.message + ")");
      rows.push_back({s.name + "/" + c, s.description, r.outcome.metrics, r.outcome.wall_time_s});
    }
    comparisons.push_back(s.name);
    return studies::comparison_files(s, runs, s.name + "/");
  }
  fmt::print("{} {}: {}\n", step, s.name, s.description);
  const studies::RunOutcome o = studies::run_scenario(s);
  if (o.result.status == sim::RunStatus::Diverged) {
    fmt::print(stderr, "ehs: {}: {}\n", s.name, o.result.message);
    return std::nullopt;
  }
  fmt::print("      steady peak error {:9.3f} um  max |u| {:6.2f} mA  (simulation {:.0f} ms)\n",
             o.metrics.steady_peak_error_m * 1e6, o.metrics.max_abs_current_mA, o.wall_time_s * 1e3);
  rows.push_back({s.name, s.description, o.metrics, o.wall_time_s});
  return studies::run_files(s, o, s.name + "/");
}

}  // namespace

void add_reproduce_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string out, scenarios;
    PlotOptions plots;
  };
  auto opt = std::make_shared<Options>();
  opt->scenarios = data_dir("scenarios/paper");
  opt->plots.scripts = {"plot_results.py"};  // every figure in one Python process (a pool of workers)
  auto* cmd = app.add_subcommand("reproduce", "Run the paper's scenarios, plot their figures, write DIR/summary.md");
  cmd->add_option("--out", opt->out, "results directory (replaced as a whole on success)")->required();
  cmd->add_option("--scenarios", opt->scenarios, "directory of scenario files")->capture_default_str();
  add_plot_options(*cmd, opt->plots);
  cmd->callback([&run, opt] {
    run = [opt] {
      using clock = std::chrono::steady_clock;
      const auto t_start = clock::now();
      const auto secs_since = [](clock::time_point t0) { return std::chrono::duration<double>(clock::now() - t0).count(); };
      const std::vector<Item> items = load_items(opt->scenarios);
      results::Publication pub(opt->out);  // checks --out; staging directory beside it (ehs/results/publication.hpp)
      const std::size_t n = items.size();
      fmt::print("reproducing {} scenario{} of {} into {}{}\n", n, n == 1 ? "" : "s", opt->scenarios, opt->out,
                 opt->plots.enabled ? ", figures after the runs" : " (no figures)");
      std::vector<SummaryRow> rows;
      std::vector<std::string> comparisons;
      for (std::size_t i = 0; i < n; ++i) {
        const scenario::Scenario& s = items[i].s;
        const auto t0 = clock::now();
        const std::string step = fmt::format("[{}/{}]", i + 1, n);
        const auto out = reproduce_item(items[i], step, rows, comparisons);
        if (!out) return kExitDiverged;  // nothing published: the staging directory is removed
        pub.write(*out);
        fmt::print("{} {}: done in {:.2f} s (files written)\n", step, s.name, secs_since(t0));
      }
      pub.write({{"summary.md", summary_markdown(rows, comparisons)}});
      const double runs_s = secs_since(t_start);
      if (opt->plots.enabled) {
        fmt::print("runs done in {:.2f} s; plotting the figures\n", runs_s);
        plot_staging(pub, opt->plots);  // throws (exit 1) if any figure failed: nothing is published then
      }
      pub.commit();
      fmt::print("wrote {} (summary.md, {}one directory per scenario) in {:.1f} s (runs {:.2f} s)\n", opt->out,
                 opt->plots.enabled ? "figures, " : "", secs_since(t_start), runs_s);
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

// SPDX-License-Identifier: BSD-3-Clause
// ehs montecarlo FILE --runs N --seed S --threads T --out DIR [--set ..] [--traces] [--no-plots]:
// draws from the [montecarlo] box of the scenario file (default +-20 % on the plant, load and
// friction), run in parallel; runs.csv, summary.json, summary.md and figures (docs/design-tools.md).
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <thread>

#include "commands.hpp"
#include "ehs/studies/montecarlo.hpp"
#include "ehs/results/publication.hpp"

namespace ehs::app {

void add_montecarlo_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string file, out;
    std::vector<std::string> sets;
    std::size_t runs = 100;
    std::uint64_t seed = 1;
    unsigned threads = 0;
    bool traces = false;
    PlotOptions plots;
  };
  auto opt = std::make_shared<Options>();
  opt->plots.scripts = {"plot_montecarlo.py"};
  auto* cmd = app.add_subcommand("montecarlo",
                                 "Monte Carlo over the scenario's [montecarlo] box; writes DIR/runs.csv, summary.json, "
                                 "summary.md and figures");
  cmd->add_option("file", opt->file, "scenario file (TOML)")->required();
  cmd->add_option("--set", opt->sets, "override a key for every draw (repeatable)");
  cmd->add_option("--runs", opt->runs, "number of draws")->capture_default_str()->check(CLI::Range(1, 10000000));
  cmd->add_option("--seed", opt->seed, "seed: draw i depends only on (seed, i)")->capture_default_str()->check(seed_validator());
  cmd->add_option("--threads", opt->threads, "worker threads (0 = all cores)")->capture_default_str();
  cmd->add_option("--out", opt->out, "output directory")->required();
  cmd->add_flag("--traces", opt->traces, "also write traces/draw_N.csv for every draw");
  add_plot_options(*cmd, opt->plots);
  cmd->callback([&run, opt] {
    run = [opt] {
      results::check_output_dir(opt->out);  // bad --out: exit 2 before any draw
      std::vector<scenario::Override> overrides;
      for (const auto& s : opt->sets) overrides.push_back(scenario::parse_override(s));
      studies::MonteCarloOptions o;
      o.runs = opt->runs;
      o.seed = opt->seed;
      o.threads = opt->threads > 0 ? opt->threads : std::max(1u, std::thread::hardware_concurrency());
      o.keep_traces = opt->traces;
      const bool tty = isatty(fileno(stdout)) != 0;
      const auto t0 = std::chrono::steady_clock::now();
      std::size_t last_line = 0;
      bool finished = false;  // the reporter thread and the final call may both see done == total
      o.progress = [&](std::size_t done, std::size_t total) {
        if (finished) return;
        finished = done == total;
        const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double rate = el > 0 ? static_cast<double>(done) / el : 0.0;
        const double left = rate > 0 ? static_cast<double>(total - done) / rate : 0.0;
        if (tty) {
          const int width = 30;
          const int fill = static_cast<int>(width * static_cast<double>(done) / static_cast<double>(total));
          fmt::print("\r[{}{}] {}/{} {:.1f} runs/s, {:.0f} s left   ", std::string(static_cast<std::size_t>(fill), '#'),
                     std::string(static_cast<std::size_t>(width - fill), ' '), done, total, rate, left);
          if (done == total) fmt::print("\n");
          std::fflush(stdout);
        } else if (done == total || done >= last_line + std::max<std::size_t>(1, total / 10)) {
          last_line = done;
          fmt::print("{}/{} draws, {:.1f} runs/s, {:.0f} s left\n", done, total, rate, left);
          std::fflush(stdout);
        }
      };
      const studies::MonteCarloResult r = studies::run_montecarlo(opt->file, overrides, o);
      publish_results(opt->out, studies::montecarlo_files(r), opt->plots);
      std::size_t diverged = 0, refused = 0;
      std::vector<double> peaks;
      for (const auto& d : r.draws) {
        diverged += d.outcome == studies::DrawOutcome::Diverged;
        refused += d.outcome == studies::DrawOutcome::Refused;
        if (d.outcome == studies::DrawOutcome::Ok) peaks.push_back(d.metrics.steady_peak_error_m * 1e6);
      }
      fmt::print("{}: {} draws on {} threads in {:.2f} s: {} diverged, {} refused; steady peak p50 {:.4g} um, p99 {:.4g} um, "
                 "max {:.4g} um (nominal {:.4g} um) -> {}\n",
                 opt->file, r.draws.size(), r.threads, r.wall_time_s, diverged, refused, studies::percentile(peaks, 50),
                 studies::percentile(peaks, 99), peaks.empty() ? 0.0 : *std::max_element(peaks.begin(), peaks.end()),
                 r.nominal.metrics.steady_peak_error_m * 1e6, opt->out);
      // A study in which no draw completed has no result: exit 3, not 0 (README.md, exit codes).
      if (peaks.empty()) {
        fmt::print(stderr, "ehs: {}: no draw completed ({} diverged, {} refused; see {}/summary.md)\n", opt->file,
                   diverged, refused, opt->out);
        return kExitDiverged;
      }
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

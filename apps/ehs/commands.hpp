// SPDX-License-Identifier: BSD-3-Clause
// Subcommands of the `ehs` tool, one file each. Each returns the process exit code:
// 0 done, 1 anything else, 2 bad input, 3 simulation stopped (diverged).
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ehs/results/output.hpp"
#include "ehs/results/publication.hpp"

namespace ehs::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitDiverged = 3;
/// ehs check verdicts (0 = stable): docs/design-tools.md.
inline constexpr int kExitCheckMarginal = 4;
inline constexpr int kExitCheckUnstable = 5;

/// --seed: a whole number in [0, 2^64 - 1] written in decimal digits (no sign, exponent or
/// fraction: "-1", "1e23" and 2^64 would otherwise wrap or saturate to some other seed).
inline CLI::Validator seed_validator() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        std::uint64_t v = 0;
        const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
        if (s.empty() || s.find_first_not_of("0123456789") != std::string::npos || r.ec != std::errc() ||
            r.ptr != s.data() + s.size()) {
          return "must be a whole number in [0, 18446744073709551615] (decimal digits), got '" + s + "'";
        }
        return {};
      },
      "SEED in [0, 2^64-1]");
}

/// Registers a subcommand on `app`; `run` is set to the function that executes it when chosen.
using Runner = std::function<int()>;
void add_run_command(CLI::App& app, Runner& run);
void add_reproduce_command(CLI::App& app, Runner& run);
void add_keys_command(CLI::App& app, Runner& run);
void add_compare_command(CLI::App& app, Runner& run);
void add_check_command(CLI::App& app, Runner& run);
void add_montecarlo_command(CLI::App& app, Runner& run);
void add_tune_command(CLI::App& app, Runner& run);
void add_sweep_command(CLI::App& app, Runner& run);
void add_replay_command(CLI::App& app, Runner& run);
void add_export_command(CLI::App& app, Runner& run);
void add_effects_command(CLI::App& app, Runner& run);
void add_excite_command(CLI::App& app, Runner& run);    // cmd_excite.cpp (docs/identification.md)
void add_identify_command(CLI::App& app, Runner& run);  // cmd_identify.cpp
void add_recovery_command(CLI::App& app, Runner& run);  // cmd_recovery.cpp

/// How results directories get their figures: each script is run as `python script DIR`. The
/// scripts are thin shims over the ehs.plot package (python/ehs/plot, docs/figures.md):
/// plot_paper.py = run figures, plot_compare.py = comparison figures, plot_results.py = both
/// (what `ehs reproduce` uses); each draws on a process pool of min(2, CPUs) workers.
struct PlotOptions {
  bool enabled = true;
  std::string python = "/usr/bin/python3";
  std::vector<std::string> scripts = {"plot_paper.py"};  ///< under data_dir("scripts")
};
void add_plot_options(CLI::App& cmd, PlotOptions& plots);

/// Runs each of `plots.scripts` on the staging directory of `pub` (Publication::run_helper: the
/// plotting process and its workers are gone when it returns or throws), then test hook
/// "plotted". Throws std::runtime_error naming the command (exit status, or why it could not start).
void plot_staging(results::Publication& pub, const PlotOptions& plots);

/// Writes `files` into `out` as a whole (staged, plotted, renamed); throws on failure, leaving
/// an existing `out` untouched.
void publish_results(const std::string& out, const std::vector<results::OutputFile>& files, const PlotOptions& plots);

/// Where the installed or source-tree scenarios and scripts are.
[[nodiscard]] std::string data_dir(const std::string& sub);

}  // namespace ehs::app

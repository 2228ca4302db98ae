// SPDX-License-Identifier: BSD-3-Clause
// Writing a results directory as a whole (results::Publication): every file into a staging directory,
// the figures plotted there, and only then the staging directory swapped in for DIR. A failure at
// any step leaves an existing DIR untouched and no staging directory behind. The one publication
// path of `ehs run`, `ehs compare` and `ehs reproduce`. The plotting process (one Python process,
// its figures drawn by a concurrent.futures process pool: python/ehs/plot/_tree.py) is run by
// the publication, which stops it and its workers before the staging directory goes
// (Publication::run_helper).
#include <fmt/format.h>
#include <sys/wait.h>

#include <cstdlib>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "commands.hpp"
#include "ehs/results/publication.hpp"

namespace ehs::app {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string exit_text(int status) {
  if (WIFEXITED(status)) return fmt::format("exit status {}", WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return fmt::format("killed by signal {}", WTERMSIG(status));
  return fmt::format("wait status {}", status);
}

}  // namespace

void plot_staging(results::Publication& pub, const PlotOptions& plots) {
  for (const auto& script : plots.scripts) {
    const std::string path = data_dir("scripts") + "/" + script;
    const std::string cmdline =
        shell_quote(plots.python) + " " + shell_quote(path) + " " + shell_quote(pub.staging_dir());
    int status = -1;
    try {
      status = pub.run_helper({plots.python, path, pub.staging_dir()});
    } catch (const std::system_error& e) {
      throw std::runtime_error("cannot start the plotting process " + cmdline + ": " + e.code().message() +
                               " (--python names the interpreter)");
    }
    if (status != 0) throw std::runtime_error("plotting failed (" + exit_text(status) + "): " + cmdline);
  }
  results::test_hook("plotted");
}

void publish_results(const std::string& out, const std::vector<results::OutputFile>& files, const PlotOptions& plots) {
  results::Publication pub(out);  // checks --out, stages beside it (see ehs/results/publication.hpp)
  pub.write(files);
  if (plots.enabled) plot_staging(pub, plots);
  pub.commit();  // the staging directory swapped in as a whole, under the lock beside --out
}

void add_plot_options(CLI::App& cmd, PlotOptions& plots) {
  cmd.add_option("--python", plots.python, "Python interpreter with matplotlib")->capture_default_str();
  cmd.add_flag("--no-plots", [&plots](std::int64_t) { plots.enabled = false; }, "skip the figures");
  // The plotting processes inherit the environment: ehs.plot reads EHS_PLOT_TITLES (docs/figures.md).
  cmd.add_flag("--titles", [](std::int64_t) { ::setenv("EHS_PLOT_TITLES", "1", 1); },
               "titles inside the figures (default: none; the captions go to captions.md beside them)");
}

}  // namespace ehs::app

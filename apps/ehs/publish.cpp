// Writing a results directory as a whole (io::Publication): every file into a staging directory,
// the figures plotted there, and only then the staging directory swapped in for DIR. A failure at
// any step leaves an existing DIR untouched and no staging directory behind. The one publication
// path of `ehs run`, `ehs compare` and `ehs reproduce`.
#include <fmt/format.h>

#include <cstdlib>
#include <stdexcept>

#include "commands.hpp"
#include "ehs/io/publication.hpp"

namespace ehs::app {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

void publish_results(const std::string& out, const std::vector<io::OutputFile>& files, const PlotOptions& plots) {
  io::Publication pub(out);  // checks --out, stages beside it (see ehs/io/publication.hpp)
  pub.write(files);
  if (plots.enabled) {
    for (const auto& script : plots.scripts) {
      const std::string path = data_dir("scripts") + "/" + script;
      const std::string cmdline =
          shell_quote(plots.python) + " " + shell_quote(path) + " " + shell_quote(pub.staging_dir());
      if (std::system(cmdline.c_str()) != 0) throw std::runtime_error("plotting failed: " + cmdline);
    }
    io::test_hook("plotted");
  }
  pub.commit();  // the staging directory swapped in as a whole, under the lock beside --out
}

void add_plot_options(CLI::App& cmd, PlotOptions& plots) {
  cmd.add_option("--python", plots.python, "Python interpreter with matplotlib")->capture_default_str();
  cmd.add_flag("--no-plots", [&plots](std::int64_t) { plots.enabled = false; }, "skip the figures");
}

}  // namespace ehs::app

// Writing a results directory as a whole: every file into a staging directory, the figures
// plotted there, and only then the staging directory renamed over DIR. A failure at any step
// leaves an existing DIR untouched and no staging directory behind.
#include <fmt/format.h>

#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "commands.hpp"

namespace ehs::app {
namespace {

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

void publish_results(const std::string& out, const std::vector<io::OutputFile>& files, const PlotOptions& plots) {
  const std::string staged = io::make_staging_dir(out);
  try {
    io::write_outputs_atomically(staged, files);
    if (plots.enabled) {
      for (const auto& script : plots.scripts) {
        const std::string path = data_dir("scripts") + "/" + script;
        const std::string cmdline = shell_quote(plots.python) + " " + shell_quote(path) + " " + shell_quote(staged);
        if (std::system(cmdline.c_str()) != 0) throw std::runtime_error("plotting failed: " + cmdline);
      }
    }
    io::replace_directory(staged, out);
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove_all(staged, ec);
    throw;
  }
}

void add_plot_options(CLI::App& cmd, PlotOptions& plots) {
  cmd.add_option("--python", plots.python, "Python interpreter with matplotlib")->capture_default_str();
  cmd.add_flag("--no-plots", [&plots](std::int64_t) { plots.enabled = false; }, "skip the figures");
}

}  // namespace ehs::app

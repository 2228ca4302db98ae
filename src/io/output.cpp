#include "ehs/io/output.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

namespace ehs::io {
namespace fs = std::filesystem;

std::string trace_csv(const std::vector<sim::TraceRow>& trace) {
  std::string out;
  out.reserve((trace.size() + 1) * sim::kTraceColumnCount * 14);
  for (std::size_t i = 0; i < sim::kTraceColumnCount; ++i) {
    out += sim::kTraceColumns[i];
    out += i + 1 < sim::kTraceColumnCount ? ',' : '\n';
  }
  for (const auto& r : trace) {
    for (std::size_t i = 0; i < sim::kTraceColumnCount; ++i) {
      fmt::format_to(std::back_inserter(out), "{:.10g}", sim::trace_value(r, i));
      out += i + 1 < sim::kTraceColumnCount ? ',' : '\n';
    }
  }
  return out;
}

std::string JsonObject::dump() const {
  toml::table t;
  for (const auto& [k, v] : numbers) {
    // JSON has no inf/nan: those are written as null by leaving them out of the numeric table.
    if (std::isfinite(v)) t.insert(k, v);
  }
  for (const auto& [k, v] : strings) t.insert(k, v);
  std::ostringstream os;
  os << toml::json_formatter{t};
  return os.str() + "\n";
}

JsonObject metrics_json(const analysis::TrackingMetrics& m, const sim::RunStats& stats,
                        const std::string& scenario_name, double wall_time_s) {
  JsonObject j;
  j.strings = {{"scenario", scenario_name}};
  j.numbers = {{"peak_error_m", m.peak_error_m},
               {"steady_peak_error_m", m.steady_peak_error_m},
               {"rms_error_m", m.rms_error_m},
               {"steady_rms_error_m", m.steady_rms_error_m},
               {"max_abs_current_mA", m.max_abs_current_mA},
               {"current_total_variation_mA", m.current_total_variation_mA},
               {"duration_s", m.duration_s},
               {"integrator_steps", static_cast<double>(stats.steps)},
               {"rhs_evaluations", static_cast<double>(stats.rhs_evaluations)},
               {"wall_time_s", wall_time_s}};
  return j;
}

std::string make_staging_dir(const std::string& dir) {
  fs::path d = fs::absolute(fs::path(dir)).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();
  fs::create_directories(d.parent_path());
  for (int attempt = 0; attempt < 1000; ++attempt) {
    fs::path staged = d.parent_path() / fmt::format(".{}.staging-{}-{}", d.filename().string(), ::getpid(), attempt);
    std::error_code ec;
    if (fs::create_directory(staged, ec)) return staged.string();
  }
  throw std::runtime_error("cannot create a staging directory beside " + d.string());
}

void write_outputs_atomically(const std::string& dir, const std::vector<OutputFile>& files) {
  const std::string staged = make_staging_dir(dir);
  try {
    for (const auto& f : files) {
      const fs::path p = fs::path(staged) / f.relative_path;
      fs::create_directories(p.parent_path());
      std::ofstream out(p, std::ios::binary);
      out << f.content;
      out.close();
      if (!out) throw std::runtime_error("cannot write " + p.string());
    }
    fs::create_directories(dir);
    for (const auto& f : files) {
      const fs::path dst = fs::path(dir) / f.relative_path;
      fs::create_directories(dst.parent_path());
      fs::rename(fs::path(staged) / f.relative_path, dst);
    }
  } catch (...) {
    std::error_code ec;
    fs::remove_all(staged, ec);
    throw;
  }
  std::error_code ec;
  fs::remove_all(staged, ec);
}

void replace_directory(const std::string& staged, const std::string& dir) {
  fs::path d = fs::absolute(fs::path(dir)).lexically_normal();
  if (d.filename().empty()) d = d.parent_path();
  fs::path old;
  if (fs::exists(d)) {
    old = d.parent_path() / fmt::format(".{}.old-{}", d.filename().string(), ::getpid());
    fs::remove_all(old);
    fs::rename(d, old);
  }
  try {
    fs::rename(staged, d);
  } catch (...) {
    if (!old.empty()) fs::rename(old, d);
    throw;
  }
  if (!old.empty()) fs::remove_all(old);
}

}  // namespace ehs::io

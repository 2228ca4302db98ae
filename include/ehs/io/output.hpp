// Run outputs: trace.csv, metrics.json, scenario.toml, written atomically.
//
// Atomic means: every file of a run is first written completely into a staging directory beside
// the destination, and only when all of them are complete are they moved into place by
// rename(2). A run that fails (bad input, divergence, a write error) leaves the destination as
// it was: no partial files, nothing lost.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "ehs/analysis/metrics.hpp"
#include "ehs/sim/recorder.hpp"

namespace ehs::io {

/// CSV text with a header row of sim::kTraceColumns.
[[nodiscard]] std::string trace_csv(const std::vector<sim::TraceRow>& trace);

/// A flat JSON object of named numbers and strings (insertion order kept).
struct JsonObject {
  std::vector<std::pair<std::string, double>> numbers;
  std::vector<std::pair<std::string, std::string>> strings;
  [[nodiscard]] std::string dump() const;
};

/// metrics.json content for one run.
[[nodiscard]] JsonObject metrics_json(const analysis::TrackingMetrics& m, const sim::RunStats& stats,
                                      const std::string& scenario_name, double wall_time_s);

/// A file to write: name relative to the destination directory (may contain '/'), and content.
struct OutputFile {
  std::string relative_path;
  std::string content;
};

/// Writes all files into `dir` atomically (see header comment). Creates `dir` if needed.
/// Throws std::runtime_error naming the path on failure, after removing the staging directory.
void write_outputs_atomically(const std::string& dir, const std::vector<OutputFile>& files);

/// Replaces the whole directory `dir` by the directory `staged` (a sibling) in one step: the old
/// directory, if any, is moved aside, `staged` is renamed to `dir`, and the old one is deleted.
void replace_directory(const std::string& staged, const std::string& dir);

/// A fresh, empty staging directory beside `dir` (same file system, so rename(2) works).
[[nodiscard]] std::string make_staging_dir(const std::string& dir);

}  // namespace ehs::io

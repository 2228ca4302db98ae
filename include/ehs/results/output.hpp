// SPDX-License-Identifier: BSD-3-Clause
// Run outputs (trace.csv, trace.columns.json, metrics.json, scenario.toml) as files to write;
// how a results directory is published: ehs/results/publication.hpp (docs/outputs.md).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "ehs/analysis/metrics.hpp"
#include "ehs/scenario/schema.hpp"
#include "ehs/sim/recorder.hpp"

namespace ehs::results {

/// Where a file's bytes go as they are produced (the staged file). write() throws on failure.
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual void write(std::string_view bytes) = 0;
};

/// trace.csv: a header row of sim::kTraceColumns, then one row per TraceRow, every value with 10
/// significant digits (the bytes of printf's "%.10g"), formatted with std::to_chars in chunks.
/// `columns`: the first that many of sim::kTraceColumns (sim::kBaseTraceColumnCount, or all of them
/// for a two-chamber plant: trace_column_count of trace_columns.hpp).
void write_trace_csv(const std::vector<sim::TraceRow>& trace, ByteSink& out,
                     std::size_t columns = sim::kBaseTraceColumnCount);
/// The same bytes as one string.
[[nodiscard]] std::string trace_csv(const std::vector<sim::TraceRow>& trace,
                                    std::size_t columns = sim::kBaseTraceColumnCount);
/// trace.csv's header row (with its newline).
[[nodiscard]] std::string trace_csv_header(std::size_t columns = sim::kBaseTraceColumnCount);
/// The most bytes one trace.csv row takes: "%.10g" is at most 17 characters
/// ("-1.234567891e-308"); 32 per value leaves room for format_g10's fixed-size copies.
inline constexpr std::size_t kTraceRowMaxChars = sim::kTraceColumnCount * 32;
/// Writes one trace.csv row of `r` (with its newline) at p, which must have kTraceRowMaxChars
/// writable bytes; returns the end.
char* format_trace_row(char* p, const sim::TraceRow& r, std::size_t columns = sim::kBaseTraceColumnCount) noexcept;

/// A flat JSON object of named numbers and strings (insertion order kept).
struct JsonObject {
  std::vector<std::pair<std::string, double>> numbers;
  std::vector<std::pair<std::string, std::string>> strings;
  [[nodiscard]] std::string dump() const;
};

/// metrics.json content for one run of scenario s (its name, and its controller's label in
/// figures from the registry: controller_label).
[[nodiscard]] JsonObject metrics_json(const analysis::TrackingMetrics& m, const sim::RunStats& stats,
                                      const scenario::Scenario& s, double wall_time_s);

/// `ehs keys --json`: every scenario key with its unit, rule, default and bounds (a JSON array).
[[nodiscard]] std::string keys_json();

/// A file to write: name relative to the destination directory (may contain '/'), and content:
/// `write` if set (it streams the bytes straight into the staged file), else `content`.
struct OutputFile {
  OutputFile(std::string path, std::string text) : relative_path(std::move(path)), content(std::move(text)) {}
  OutputFile(std::string path, std::function<void(ByteSink&)> writer)
      : relative_path(std::move(path)), write(std::move(writer)) {}
  std::string relative_path;
  std::string content;
  std::function<void(ByteSink&)> write;
};

}  // namespace ehs::results

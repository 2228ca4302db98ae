// SPDX-License-Identifier: BSD-3-Clause
// trace.csv formatted on a second thread while a run goes (docs/outputs.md, "Speed").
#pragma once

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "ehs/sim/recorder.hpp"

namespace ehs::results {

/// A sim::SampleSink that formats the rows it is given as trace.csv: the run hands it blocks of
/// rows, a worker thread formats them (output.hpp's format_trace_row), and finish() returns the
/// whole text, byte for byte trace_csv() of the same rows. Formatting thus overlaps the
/// simulation instead of following it. If no thread can be started, finish() formats the rows
/// itself (same bytes).
class TraceCsvFormatter final : public sim::SampleSink {
 public:
  explicit TraceCsvFormatter(std::size_t columns = sim::kBaseTraceColumnCount);
  ~TraceCsvFormatter() override;
  TraceCsvFormatter(const TraceCsvFormatter&) = delete;
  TraceCsvFormatter& operator=(const TraceCsvFormatter&) = delete;

  void begin(double, double) override {}
  void sample(const sim::TraceRow& row) override;
  /// The header and every row given so far. Once only.
  [[nodiscard]] std::string finish();

 private:
  static constexpr std::size_t kBlockRows = 512;
  void hand_over();
  void work();
  void format(const std::vector<sim::TraceRow>& rows);

  std::vector<sim::TraceRow> block_;  // filled by sample(), handed over when kBlockRows long
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<std::vector<sim::TraceRow>> queue_;  // handed over, not yet formatted
  bool done_ = false;
  std::string text_;  // the worker's output (read after join)
  std::size_t columns_;
  std::thread worker_;
};

}  // namespace ehs::results

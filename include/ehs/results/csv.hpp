// SPDX-License-Identifier: BSD-3-Clause
// The one CSV writer of the tables ehs writes (runs.csv, sweep.csv, effects.csv, replay.csv;
// docs/outputs.md): RFC 4180 text, fields separated by ',', each row ended by '\n', a field quoted
// (with its inner quotes doubled) exactly when it holds a comma, a quote, CR or LF. Numbers are
// formatted by the caller (each file documents its digits) and are never quoted. trace.csv, the
// one table of numbers only and the hot path of every run, has its own fixed-size formatter
// (results/output.hpp).
#pragma once

#include <string>
#include <string_view>
#include <utility>

namespace ehs::results {

/// `s` as one RFC 4180 field.
[[nodiscard]] std::string csv_field(std::string_view s);

class CsvWriter {
 public:
  /// Appends a field to the current row (quoted where RFC 4180 needs it).
  CsvWriter& cell(std::string_view text);
  /// Ends the current row.
  CsvWriter& end_row();
  [[nodiscard]] const std::string& text() const noexcept { return text_; }
  [[nodiscard]] std::string take() noexcept { return std::move(text_); }

 private:
  std::string text_;
  bool row_started_ = false;
};

}  // namespace ehs::results

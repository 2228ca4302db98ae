// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/results/csv.hpp"

#include <utility>

namespace ehs::results {

std::string csv_field(std::string_view s) {
  if (s.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(s);
  std::string q = "\"";
  for (const char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  return q + "\"";
}

CsvWriter& CsvWriter::cell(std::string_view text) {
  if (row_started_) text_ += ',';
  text_ += csv_field(text);
  row_started_ = true;
  return *this;
}

CsvWriter& CsvWriter::end_row() {
  text_ += '\n';
  row_started_ = false;
  return *this;
}

}  // namespace ehs::results

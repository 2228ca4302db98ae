// SPDX-License-Identifier: BSD-3-Clause
// trace.columns.json: the unit and meaning of every trace.csv column, written beside trace.csv by
// every run (docs/outputs.md). trace.csv stays a plain CSV with one header row; the sidecar gives
// units to any reader:
//   cols = json.load(open("trace.columns.json"))["columns"]
//   units = {c["name"]: c["unit"] for c in cols}          # e.g. units["x3"] == "Pa"
// The estimate columns z1_hat..z4_hat carry what the scenario's controller estimates, so their
// units and meaning depend on controller.type (and ladrc.order).
#pragma once

#include <string>
#include <vector>

#include "ehs/scenario/scenario.hpp"

namespace ehs::results {

struct TraceColumn {
  std::string name;  ///< as in the CSV header (sim::kTraceColumns)
  std::string unit;  ///< SI-style unit ("m", "m/s^2", "Pa", "mA", "rad/s"); "1" for a value that is always 0
  std::string meaning;
};

/// How many of sim::kTraceColumns trace.csv has: the base columns, and for a two-chamber plant
/// its chamber pressures and end-stop force too.
[[nodiscard]] std::size_t trace_column_count(const scenario::Scenario& s) noexcept;

/// One entry per trace.csv column, in CSV order.
[[nodiscard]] std::vector<TraceColumn> trace_columns(const scenario::Scenario& s);

/// {"file": "trace.csv", "columns": [{"name", "unit", "meaning"}, ...]} (JSON, CSV order).
[[nodiscard]] std::string trace_columns_json(const scenario::Scenario& s);

}  // namespace ehs::results

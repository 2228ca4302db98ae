// SPDX-License-Identifier: BSD-3-Clause
// Replay: the scenario's sampled controller (scenario::make_controller, the construction of
// `ehs run`) run over a logged sequence of samples, row by row, as the real-time task would have
// run it (docs/outputs.md, "ehs replay").
//
// The log: a CSV with one header row. Columns, by these names: the real-valued fields of
// rt::AxisInput as it describes them, then current_mA (or renamed, ReplayOptions::columns, e.g.
// time_s=t and position_m=y for an `ehs run` trace.csv):
//   time_s                      required, finite, strictly increasing
//   position_m                  required (nan is passed on: the controller rejects the sample)
//   load_pressure_Pa            optional (nan = not measured)
//   setpoint_m                  optional: streamed setpoint (AxisInput); absent = the
//                               scenario's built-in reference at time_s
//   setpoint_velocity_m_s, setpoint_acceleration_m_s2, setpoint_jerk_m_s3
//                               optional derivatives of the streamed setpoint (absent = the cubic
//                               fit, or the shaper at a finite reference.shaper_bandwidth_rad_s)
//   current_mA                  optional: the logged command, compared with the replayed one
// A bad log (missing file or column, a value that is not a number, a non-finite or non-increasing
// time, no data row) throws scenario::ScenarioError naming the line and the column. Other columns
// are ignored.
// adc passes the logged position through the scenario's position ADC (sensors.position:
// quantisation and range, no noise) first: a logged ADC reading printed with fewer digits than
// its code needs gets its exact code back (an `ehs run` trace has 10 significant digits).
// nominal_times takes each time stamp as the nearest sample instant k Ts of the scenario's
// controller (k = round(t / Ts)), for a log whose times are nominal instants printed with few
// digits; not for a rig log with real (jittered) time stamps.
#pragma once

#include <cstddef>
#include <istream>
#include <map>
#include <string>
#include <vector>

#include "ehs/results/output.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::studies {

struct ReplayColumn {
  std::string name;
  bool required = false;
};
/// The log's columns, in order: AxisInput's real fields (a field whose rule refuses NaN is
/// required), then current_mA.
[[nodiscard]] const std::vector<ReplayColumn>& replay_columns();

struct ReplayOptions {
  std::map<std::string, std::string> columns;  ///< column name -> the log's header for it
  bool adc = false;
  bool nominal_times = false;
};
/// Adds "NAME=HEADER" (`ehs replay --column`) to o.columns; throws scenario::ScenarioError naming
/// --column and the rule if NAME is not a replay column or HEADER is empty.
void add_column_rename(ReplayOptions& o, const std::string& spec);

struct ReplayResult {
  std::size_t rows = 0;
  std::size_t accepted = 0;    ///< rows whose status is >= 0 (the controller took the sample)
  std::size_t non_finite = 0;  ///< rows with a non-finite setpoint or command
  bool logged_command = false;
  std::size_t compared = 0;     ///< rows compared with the logged command
  double max_abs_difference_mA = 0.0;
  double rms_difference_mA = 0.0;
  double max_relative_difference = 0.0;  ///< |difference| / max(1 mA, |logged|)
  std::map<std::string, long> status_counts;  ///< by rt::status_name
  std::vector<results::OutputFile> files;     ///< replay.csv, replay.columns.json, summary.json
  /// A replay in which the controller took no sample, or gave a non-finite output, went badly.
  [[nodiscard]] bool ok() const noexcept { return accepted > 0 && non_finite == 0; }
};

/// Replays the log at `log_path` through `s`'s controller. Throws scenario::ScenarioError if `s`
/// is not sampled or the log is bad.
[[nodiscard]] ReplayResult run_replay(const scenario::Scenario& s, const std::string& log_path, const ReplayOptions& o);
/// The same of a log's CSV text (`origin` names it in messages, as a path would).
[[nodiscard]] ReplayResult run_replay_text(const scenario::Scenario& s, const std::string& log_csv,
                                           const std::string& origin, const ReplayOptions& o);
/// The same of a log read from `in`.
[[nodiscard]] ReplayResult run_replay(const scenario::Scenario& s, std::istream& in, const std::string& origin,
                                      const ReplayOptions& o);

}  // namespace ehs::studies

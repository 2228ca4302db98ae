// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/studies/replay.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string_view>

#include "ehs/results/csv.hpp"
#include "ehs/results/json_text.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/scenario/controllers.hpp"
#include "ehs/scenario/log_csv.hpp"

namespace ehs::studies {
namespace {

// The log's columns from AxisInput's description (replay_columns()), as indices.
struct LogColumns {
  std::vector<std::string> names;
  std::vector<bool> required;
  void number(double&, const param::Info& i, const param::Range& r) {
    names.emplace_back(i.name);
    required.push_back(!r.ok(rt::AxisInput::kNotGiven));
  }
  void flag(bool&, const param::Info&) {}  // enabled: not a log column
  [[nodiscard]] std::size_t at(std::string_view name) const {
    for (std::size_t c = 0; c < names.size(); ++c) {
      if (names[c] == name) return c;
    }
    throw std::logic_error(fmt::format("replay: AxisInput describes no field {}", name));
  }
};
const LogColumns& log_columns() {
  static const LogColumns cols = [] {
    LogColumns c;
    rt::AxisInput in;
    in.describe(c);
    c.names.emplace_back("current_mA");
    c.required.push_back(false);
    return c;
  }();
  return cols;
}

/// The AxisInput of a row: every described real field from its column (NaN if absent).
rt::AxisInput input_of(const std::vector<double>& row) {
  struct Fill {
    const std::vector<double>& v;
    std::size_t k = 0;
    void number(double& x, const param::Info&, const param::Range&) { x = v[k++]; }
    void flag(bool&, const param::Info&) {}
  };
  rt::AxisInput in;
  Fill f{row};
  in.describe(f);
  return in;
}

[[noreturn]] void bad_log(const std::string& log, const std::string& what) {
  throw scenario::ScenarioError(fmt::format("replay log {}: {}", log, what));
}

struct Log {
  std::vector<std::optional<std::size_t>> index;  ///< CSV column of each name, if present
  std::vector<std::string> header;                ///< the header it was found under
  std::size_t header_fields = 0;
  std::vector<std::vector<double>> rows;          ///< one value per log column, NaN if absent
};

/// The header row: where each column is; the required ones must be there.
Log read_header(const std::string& path, const std::string& line, const std::map<std::string, std::string>& rename) {
  const std::vector<std::string_view> head = scenario::split_log_line(line);
  const LogColumns& cols = log_columns();
  const std::size_t n_cols = cols.names.size(), setpoint = cols.at("setpoint_m");
  Log log;
  log.index.resize(n_cols);
  log.header.resize(n_cols);
  log.header_fields = head.size();
  for (std::size_t c = 0; c < n_cols; ++c) {
    const std::string& name = cols.names[c];
    const auto it = rename.find(name);
    const std::string want = it == rename.end() ? name : it->second;
    const auto found = std::find(head.begin(), head.end(), want);
    if (found != head.end()) {
      log.index[c] = static_cast<std::size_t>(found - head.begin());
      log.header[c] = want;
    }
    if (cols.required[c] && !log.index[c]) {
      bad_log(path, fmt::format("line 1 (header): the required column '{}' is missing{} (columns: {})", want,
                                want == name ? "" : fmt::format(" (--column {}={})", name, want), line.substr(0, 200)));
    }
  }
  for (std::size_t c = 0; c < n_cols; ++c) {
    if (log.index[c] && c != setpoint && cols.names[c].starts_with("setpoint_") && !log.index[setpoint]) {
      bad_log(path, "line 1 (header): setpoint derivatives are given without the column setpoint_m");
    }
  }
  return log;
}

/// One data row (line `line_no`): every present column a number, the time finite and increasing.
std::vector<double> read_row(const std::string& path, const Log& log, std::string_view line, std::size_t line_no,
                             double last_t) {
  const LogColumns& cols = log_columns();
  const std::size_t time = cols.at("time_s");
  const std::vector<std::string_view> f = scenario::split_log_line(line);
  std::vector<double> r(cols.names.size(), rt::AxisInput::kNotGiven);
  for (std::size_t c = 0; c < r.size(); ++c) {
    if (!log.index[c]) continue;
    const std::size_t i = *log.index[c];
    if (i >= f.size()) {
      bad_log(path, fmt::format("line {}, column '{}': missing (the row has {} fields, the header {})", line_no,
                                log.header[c], f.size(), log.header_fields));
    }
    const auto v = scenario::parse_log_number(f[i]);
    const std::string cell(f[i].substr(0, 40));
    if (!v) bad_log(path, fmt::format("line {}, column '{}': '{}' is not a number", line_no, log.header[c], cell));
    if (std::isinf(*v) && c != time) {  // the time's own rule below says "must be finite"
      bad_log(path, fmt::format("line {}, column '{}': '{}' is infinite (a logged value is finite, or nan = not "
                                "measured)", line_no, log.header[c], cell));
    }
    r[c] = *v;
  }
  const double t = r[time];
  if (!std::isfinite(t)) {
    bad_log(path, fmt::format("line {}, column '{}': the time must be finite (got {})", line_no, log.header[time], t));
  }
  if (!(t > last_t)) {
    bad_log(path, fmt::format("line {}, column '{}': the time must increase strictly (got {} after {})", line_no,
                              log.header[time], t, last_t));
  }
  return r;
}

Log read_log(std::istream& in, const std::string& path, const std::map<std::string, std::string>& rename) {
  std::string line;
  if (!std::getline(in, line)) bad_log(path, "is empty (a header row is required)");
  Log log = read_header(path, line, rename);
  const std::size_t time = log_columns().at("time_s");
  std::size_t line_no = 1;
  double last_t = -INFINITY;
  while (std::getline(in, line)) {
    ++line_no;
    if (scenario::trim_field(line).empty()) continue;
    log.rows.push_back(read_row(path, log, line, line_no, last_t));
    last_t = log.rows.back()[time];
  }
  if (log.rows.empty()) bad_log(path, "has no data row");
  return log;
}

/// Each time stamp as the nearest sample instant k Ts (ReplayOptions::nominal_times).
void to_nominal_times(const std::string& path, Log& log, double Ts) {
  const std::size_t time = log_columns().at("time_s");
  long long last_k = 0;
  for (std::size_t i = 0; i < log.rows.size(); ++i) {
    const long long k = std::llround(log.rows[i][time] / Ts);
    if (i > 0 && k <= last_k) {
      bad_log(path, fmt::format("column '{}': with --nominal-times, the row of time {} falls on the sample instant "
                                "of the row before it (k = {}, Ts = {} s)",
                                log.header[time], log.rows[i][time], k, Ts));
    }
    last_k = k;
    log.rows[i][time] = static_cast<double>(k) * Ts;
  }
}

/// A replay.csv cell: the shortest round-trip text, empty for NaN (not given: docs/realtime-core.md).
std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }

/// Runs the controller over the rows; fills the counts of r and returns replay.csv.
std::string replay_rows(const scenario::Scenario& s, rt::AxisController& controller, const Log& log,
                        const ReplayOptions& o, ReplayResult& r) {
  const LogColumns& lc = log_columns();
  const std::size_t kPosition = lc.at("position_m"), kCurrent = lc.at("current_mA");
  controller.reset();
  results::CsvWriter csv;
  for (const char* h : {"t", "setpoint", "position", "command", "status"}) csv.cell(h);
  if (r.logged_command) csv.cell("logged_command").cell("difference");
  csv.end_row();
  double sum_sq = 0.0;
  for (const auto& v : log.rows) {
    rt::AxisInput in = input_of(v);
    if (o.adc) in.position_m = s.sensors.position.measure(v[kPosition], 0.0);
    rt::AxisOutput out;
    const rt::Status st = controller.step(in, out);
    ++r.status_counts[rt::status_name(st)];
    if (static_cast<int>(st) >= 0) ++r.accepted;
    if (!std::isfinite(out.reference_m) || !std::isfinite(out.current_mA)) ++r.non_finite;
    csv.cell(csv_number(in.time_s)).cell(csv_number(out.reference_m)).cell(csv_number(in.position_m));
    csv.cell(csv_number(out.current_mA)).cell(fmt::format("{}", static_cast<int>(st)));
    if (r.logged_command) {
      const double d = out.current_mA - v[kCurrent];
      csv.cell(csv_number(v[kCurrent])).cell(csv_number(d));
      if (std::isfinite(d)) {
        r.max_abs_difference_mA = std::max(r.max_abs_difference_mA, std::fabs(d));
        r.max_relative_difference = std::max(r.max_relative_difference, std::fabs(d) / std::max(1.0, std::fabs(v[kCurrent])));
        sum_sq += d * d;
        ++r.compared;
      }
    }
    csv.end_row();
  }
  r.rms_difference_mA = r.compared > 0 ? std::sqrt(sum_sq / static_cast<double>(r.compared)) : 0.0;
  return csv.take();
}

std::string columns_json(const Log& log, const ReplayOptions& o, bool streamed, bool logged) {
  const LogColumns& lc = log_columns();
  const std::string& time = log.header[lc.at("time_s")];
  nlohmann::ordered_json cols = nlohmann::ordered_json::array();
  auto col = [&cols](const char* name, const char* unit, const std::string& meaning) {
    cols.push_back({{"name", name}, {"unit", unit}, {"meaning", meaning}});
  };
  col("t", "s", "the time stamp given to the controller (the log's " + time +
                    (o.nominal_times ? ", as the nearest sample instant k Ts)" : ")"));
  col("setpoint", "m",
      streamed ? "the setpoint x1d the controller used (streamed from the log's " + log.header[lc.at("setpoint_m")] + ")"
               : "the setpoint x1d the controller used (the scenario's built-in reference)");
  col("position", "m", "the position given to the controller (the log's " + log.header[lc.at("position_m")] +
                           (o.adc ? ", through the scenario's position ADC)" : ")"));
  col("command", "mA", "the replayed controller's valve command");
  col("status", "1",
      "the controller's status code (ehs::rt::Status: 0 ok, 1 saturated, 2 recovered, 3 late, 4 early, "
      "5 disabled, < 0 the sample was rejected; docs/realtime-core.md)");
  if (logged) {
    col("logged_command", "mA", "the log's command (" + log.header[lc.at("current_mA")] + ")");
    col("difference", "mA", "command - logged_command");
  }
  return results::json_text(nlohmann::ordered_json{{"file", "replay.csv"}, {"columns", std::move(cols)}});
}

std::string summary_json(const scenario::Scenario& s, const std::string& path, const Log& log, const ReplayOptions& o,
                         bool streamed, const ReplayResult& r) {
  const LogColumns& lc = log_columns();
  const std::size_t time = lc.at("time_s");
  nlohmann::ordered_json j = {{"scenario", s.name},
                              {"controller", s.controller.type},
                              {"log", path},
                              {"rows", log.rows.size()},
                              {"time_first_s", log.rows.front()[time]},
                              {"time_last_s", log.rows.back()[time]},
                              {"setpoint", streamed ? "streamed" : "reference"},
                              {"adc", o.adc},
                              {"nominal_times", o.nominal_times}};
  nlohmann::ordered_json used = nlohmann::ordered_json::object();
  for (std::size_t c = 0; c < lc.names.size(); ++c) {
    if (log.index[c]) used[lc.names[c]] = log.header[c];
  }
  j["columns"] = std::move(used);
  j["status_counts"] = r.status_counts;
  j["logged_command"] = nullptr;
  if (r.logged_command) {
    j["logged_command"] = {{"compared_rows", r.compared},
                           {"max_abs_difference_mA", r.max_abs_difference_mA},
                           {"rms_difference_mA", r.rms_difference_mA},
                           {"max_relative_difference", r.max_relative_difference}};
  }
  return results::json_text(j);
}

}  // namespace

const std::vector<ReplayColumn>& replay_columns() {
  static const std::vector<ReplayColumn> cols = [] {
    std::vector<ReplayColumn> v;
    const LogColumns& lc = log_columns();
    for (std::size_t c = 0; c < lc.names.size(); ++c) v.push_back({lc.names[c], lc.required[c]});
    return v;
  }();
  return cols;
}

void add_column_rename(ReplayOptions& o, const std::string& spec) {
  const auto eq = spec.find('=');
  const std::string name = spec.substr(0, eq);
  const auto& names = log_columns().names;
  const bool known = std::find(names.begin(), names.end(), name) != names.end();
  if (eq == std::string::npos || eq + 1 == spec.size() || !known) {
    throw scenario::ScenarioError(
        fmt::format("--column: must be NAME=HEADER with NAME one of {} (got '{}')", fmt::join(names, ", "), spec));
  }
  o.columns[name] = spec.substr(eq + 1);
}

ReplayResult run_replay(const scenario::Scenario& s, const std::string& log_path, const ReplayOptions& o) {
  std::ifstream in(log_path, std::ios::binary);
  if (!in) bad_log(log_path, "cannot be read (no such file, or not readable)");
  return run_replay(s, in, log_path, o);
}

ReplayResult run_replay_text(const scenario::Scenario& s, const std::string& log_csv, const std::string& origin,
                             const ReplayOptions& o) {
  std::istringstream in(log_csv);
  return run_replay(s, in, origin, o);
}

ReplayResult run_replay(const scenario::Scenario& s, std::istream& in, const std::string& log_path,
                        const ReplayOptions& o) {
  if (s.sim.mode != scenario::SimMode::Sampled) {
    throw scenario::ScenarioError(s.name + ": sim.mode: replay needs a sampled controller (sim.mode = \"sampled\")");
  }
  Log log = read_log(in, log_path, o.columns);
  const auto controller = scenario::make_controller(s);
  if (o.nominal_times) to_nominal_times(log_path, log, controller->sample_time_s());
  const LogColumns& lc = log_columns();
  const bool streamed = log.index[lc.at("setpoint_m")].has_value();
  ReplayResult r;
  r.rows = log.rows.size();
  r.logged_command = log.index[lc.at("current_mA")].has_value();
  std::string csv = replay_rows(s, *controller, log, o, r);
  r.files.emplace_back("replay.csv", std::move(csv));
  r.files.emplace_back("replay.columns.json", columns_json(log, o, streamed, r.logged_command));
  r.files.emplace_back("summary.json", summary_json(s, log_path, log, o, streamed, r));
  return r;
}

}  // namespace ehs::studies

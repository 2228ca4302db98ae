// SPDX-License-Identifier: BSD-3-Clause
// ehs replay LOG.csv --scenario FILE --out DIR [--column NAME=HEADER]... [--set KEY=VALUE]... [--adc]
//            [--nominal-times]
//
// Runs the scenario's sampled controller (make_controller: the same construction as `ehs run`)
// over a logged sequence of samples, row by row, as the real-time task would have run it, and
// writes, atomically (io::publish_directory: staged beside DIR, swapped in as a whole):
//   replay.csv           t, setpoint, position, command, status (+ logged_command, difference)
//   replay.columns.json  the unit and meaning of every column
//   summary.json         rows, time span, columns used, status counts, command differences
//
// The log: a CSV with one header row. Columns, by these names: the real-valued fields of
// rt::AxisInput as it describes them, then current_mA (or renamed with --column NAME=HEADER, e.g.
// --column time_s=t --column position_m=y for an `ehs run` trace.csv):
//   time_s                      required, finite, strictly increasing
//   position_m                  required (nan is passed on: the controller rejects the sample)
//   load_pressure_Pa            optional (nan = not measured)
//   setpoint_m                  optional: streamed setpoint (AxisInput); absent = the
//                               scenario's built-in reference at time_s
//   setpoint_velocity_m_s, setpoint_acceleration_m_s2, setpoint_jerk_m_s3
//                               optional derivatives of the streamed setpoint (absent = the cubic
//                               fit, or the shaper at a finite reference.shaper_bandwidth_rad_s)
//   current_mA                  optional: the logged command, compared with the replayed one
// Bad log (missing file or column, a value that is not a number, a non-finite or non-increasing
// time, no data row): exit 2, naming the line and the column. Other columns are ignored.
// --adc passes the logged position through the scenario's position ADC (sensors.position:
// quantisation and range, no noise) first: a logged ADC reading printed with fewer digits than
// its code needs gets its exact code back (an `ehs run` trace has 10 significant digits).
// --nominal-times takes each time stamp as the nearest sample instant k Ts of the scenario's
// controller (k = round(t / Ts)), for a log whose times are nominal instants printed with few
// digits; not for a rig log with real (jittered) time stamps.
// Both together make the replay of an `ehs run` trace (every sample written) reproduce its
// command u to the 10 digits it was printed with (tests/cli_replay_test.py).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "commands.hpp"
#include "ehs/io/controllers.hpp"
#include "ehs/io/publication.hpp"
#include "ehs/io/scenario.hpp"
#include "ehs/rt/axis_controller.hpp"

namespace ehs::app {

namespace {

// The log's columns: the real-valued fields of rt::AxisInput by their described names, in the
// description's order (AxisInput::describe; a field whose rule refuses NaN, time_s and position_m,
// is required, the others are optional: NaN = not given), then the logged command current_mA.
struct LogColumns {
  std::vector<std::string_view> names;
  std::vector<bool> required;
  void number(double&, const param::Info& i, const param::Range& r) {
    names.push_back(i.name);
    required.push_back(!r.ok(rt::AxisInput::kNotGiven));
  }
  void flag(bool&, const param::Info&) {}  // enabled: not a log column
  /// The index of a column the replay treats specially.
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
    c.names.push_back("current_mA");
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
  throw io::ScenarioError(fmt::format("replay log {}: {}", log, what));
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t c = line.find(',', start);
    out.push_back(trim(line.substr(start, c == std::string_view::npos ? std::string_view::npos : c - start)));
    if (c == std::string_view::npos) break;
    start = c + 1;
  }
  return out;
}

std::optional<double> parse_number(std::string_view s) {
  if (s.empty()) return std::nullopt;
  if (s.front() == '+') s.remove_prefix(1);
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) return std::nullopt;
  return v;
}

struct LogRow {
  std::vector<double> v;  ///< one value per log column (log_columns()), NaN if absent
};

struct Log {
  std::vector<std::optional<std::size_t>> index;  ///< CSV column of each name, if present
  std::vector<std::string> header;                ///< the header it was found under
  std::vector<LogRow> rows;
};

Log read_log(const std::string& path, const std::map<std::string, std::string>& rename) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad_log(path, "cannot be read (no such file, or not readable)");
  std::string line;
  if (!std::getline(in, line)) bad_log(path, "is empty (a header row is required)");
  const std::vector<std::string_view> head = split(line);
  std::vector<std::string> names(head.begin(), head.end());
  const LogColumns& cols = log_columns();
  const std::size_t n_cols = cols.names.size(), time = cols.at("time_s"), setpoint = cols.at("setpoint_m");
  Log log;
  log.index.resize(n_cols);
  log.header.resize(n_cols);
  for (std::size_t c = 0; c < n_cols; ++c) {
    const std::string_view name = cols.names[c];
    const auto it = rename.find(std::string(name));
    const std::string want = it == rename.end() ? std::string(name) : it->second;
    for (std::size_t i = 0; i < names.size(); ++i) {
      if (names[i] == want) {
        log.index[c] = i;
        log.header[c] = want;
        break;
      }
    }
    if (cols.required[c] && !log.index[c]) {
      bad_log(path, fmt::format("line 1 (header): the required column '{}' is missing{} (columns: {})", want,
                                want == name ? "" : fmt::format(" (--column {}={})", name, want),
                                line.substr(0, 200)));
    }
  }
  for (std::size_t c = 0; c < n_cols; ++c) {
    if (log.index[c] && c != setpoint && cols.names[c].starts_with("setpoint_") && !log.index[setpoint]) {
      bad_log(path, "line 1 (header): setpoint derivatives are given without the column setpoint_m");
    }
  }
  std::size_t line_no = 1;
  double last_t = -INFINITY;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::vector<std::string_view> f = split(line);
    LogRow r{std::vector<double>(n_cols, rt::AxisInput::kNotGiven)};
    for (std::size_t c = 0; c < n_cols; ++c) {
      if (!log.index[c]) continue;
      const std::size_t i = *log.index[c];
      if (i >= f.size()) {
        bad_log(path, fmt::format("line {}, column '{}': missing (the row has {} fields, the header {})", line_no,
                                  log.header[c], f.size(), names.size()));
      }
      const auto v = parse_number(f[i]);
      if (!v) {
        bad_log(path, fmt::format("line {}, column '{}': '{}' is not a number", line_no, log.header[c],
                                  std::string(f[i].substr(0, 40))));
      }
      if (std::isinf(*v) && c != time) {  // the time's own rule below says "must be finite"
        bad_log(path, fmt::format("line {}, column '{}': '{}' is infinite (a logged value is finite, or nan = not "
                                  "measured)", line_no, log.header[c], std::string(f[i].substr(0, 40))));
      }
      r.v[c] = *v;
    }
    const double t = r.v[time];
    if (!std::isfinite(t)) {
      bad_log(path, fmt::format("line {}, column '{}': the time must be finite (got {})", line_no, log.header[time], t));
    }
    if (!(t > last_t)) {
      bad_log(path, fmt::format("line {}, column '{}': the time must increase strictly (got {} after {})", line_no,
                                log.header[time], t, last_t));
    }
    last_t = t;
    log.rows.push_back(r);
  }
  if (log.rows.empty()) bad_log(path, "has no data row");
  return log;
}

std::string json_string(std::string_view s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      o += fmt::format("\\u{:04x}", static_cast<unsigned char>(c));
    } else {
      o += c;
    }
  }
  return o + "\"";
}

std::string json_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : "null"; }

/// A replay.csv cell: the shortest round-trip text, empty for NaN (not given: docs/realtime-core.md).
std::string csv_number(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }

}  // namespace

void add_replay_command(CLI::App& app, Runner& run) {
  struct Options {
    std::string log, scenario, out;
    std::vector<std::string> sets, columns;
    bool adc = false, nominal_times = false;
  };
  auto opt = std::make_shared<Options>();
  auto* cmd = app.add_subcommand(
      "replay", "Run a scenario's controller over a logged sequence; writes DIR/replay.csv, DIR/replay.columns.json, "
                "DIR/summary.json");
  const LogColumns& log_cols = log_columns();
  std::vector<std::string> described;
  for (std::size_t c = 0; c < log_cols.names.size(); ++c) {
    described.push_back(fmt::format("{}{}", log_cols.names[c], log_cols.required[c] ? " (required)" : ""));
  }
  cmd->add_option("log", opt->log,
                  fmt::format("log CSV with the columns {} (setpoint_m absent: the built-in reference; its "
                              "derivatives absent: the cubic fit, or the shaper at a finite reference.shaper_bandwidth_rad_s)",
                              fmt::join(described, ", ")))
      ->required();
  cmd->add_option("--scenario", opt->scenario, "scenario file (TOML) whose controller is replayed")->required();
  cmd->add_option("--out", opt->out, "output directory (replaced as a whole on success; docs/outputs.md)")->required();
  cmd->add_option("--column", opt->columns, "the log's header for a column, NAME=HEADER, e.g. time_s=t (repeatable)");
  cmd->add_option("--set", opt->sets, "override a scenario key (repeatable)");
  cmd->add_flag("--nominal-times", opt->nominal_times,
                "take each time stamp as the nearest sample instant k Ts of the controller");
  cmd->add_flag("--adc", opt->adc, "pass the logged position through the scenario's position ADC (no noise) first");
  cmd->callback([&run, opt] {
    run = [opt] {
      std::map<std::string, std::string> rename;
      for (const std::string& c : opt->columns) {
        const auto eq = c.find('=');
        const std::string name = c.substr(0, eq);
        const auto& names = log_columns().names;
        const bool known = std::find(names.begin(), names.end(), name) != names.end();
        if (eq == std::string::npos || eq + 1 == c.size() || !known) {
          throw io::ScenarioError(fmt::format("--column: must be NAME=HEADER with NAME one of {} (got '{}')",
                                              fmt::join(names, ", "), c));
        }
        rename[name] = c.substr(eq + 1);
      }
      std::vector<io::Override> overrides;
      for (const auto& s : opt->sets) overrides.push_back(io::parse_override(s));
      const io::Scenario s = io::load_scenario(opt->scenario, overrides);
      if (s.sim.mode != io::SimMode::Sampled) {
        throw io::ScenarioError(s.name + ": sim.mode: replay needs a sampled controller (sim.mode = \"sampled\")");
      }
      io::check_output_dir(opt->out);
      Log log = read_log(opt->log, rename);
      const LogColumns& lc = log_columns();
      const std::size_t kTime = lc.at("time_s"), kPosition = lc.at("position_m"), kSetpoint = lc.at("setpoint_m"),
                        kCurrent = lc.at("current_mA");
      const auto controller = io::make_controller(s);
      controller->reset();
      if (opt->nominal_times) {
        const double Ts = controller->sample_time_s();
        long long last_k = 0;
        for (std::size_t i = 0; i < log.rows.size(); ++i) {
          const long long k = std::llround(log.rows[i].v[kTime] / Ts);
          if (i > 0 && k <= last_k) {
            bad_log(opt->log, fmt::format("column '{}': with --nominal-times, the row of time {} falls on the sample "
                                          "instant of the row before it (k = {}, Ts = {} s)",
                                          log.header[kTime], log.rows[i].v[kTime], k, Ts));
          }
          last_k = k;
          log.rows[i].v[kTime] = static_cast<double>(k) * Ts;
        }
      }

      const bool logged = log.index[kCurrent].has_value();
      const bool streamed = log.index[kSetpoint].has_value();
      std::string csv = logged ? "t,setpoint,position,command,status,logged_command,difference\n"
                               : "t,setpoint,position,command,status\n";
      std::map<std::string, long> status_counts;
      double max_diff = 0.0, sum_sq = 0.0, max_rel = 0.0;
      std::size_t compared = 0, accepted = 0, non_finite = 0;
      for (const LogRow& r : log.rows) {
        rt::AxisInput in = input_of(r.v);
        if (opt->adc) in.position_m = s.sensors.position.measure(r.v[kPosition], 0.0);
        rt::AxisOutput out;
        const rt::Status st = controller->step(in, out);
        ++status_counts[rt::status_name(st)];
        if (static_cast<int>(st) >= 0) ++accepted;
        if (!std::isfinite(out.reference_m) || !std::isfinite(out.current_mA)) ++non_finite;
        csv += fmt::format("{},{},{},{},{}", csv_number(in.time_s), csv_number(out.reference_m),
                           csv_number(in.position_m), csv_number(out.current_mA), static_cast<int>(st));
        if (logged) {
          const double d = out.current_mA - r.v[kCurrent];
          csv += fmt::format(",{},{}", csv_number(r.v[kCurrent]), csv_number(d));
          if (std::isfinite(d)) {
            max_diff = std::max(max_diff, std::fabs(d));
            max_rel = std::max(max_rel, std::fabs(d) / std::max(1.0, std::fabs(r.v[kCurrent])));
            sum_sq += d * d;
            ++compared;
          }
        }
        csv += '\n';
      }

      std::string cols = "{\"file\": \"replay.csv\", \"columns\": [\n";
      auto col = [&cols](const char* name, const char* unit, const std::string& meaning, bool last = false) {
        cols += fmt::format("  {{\"name\": \"{}\", \"unit\": \"{}\", \"meaning\": {}}}{}\n", name, unit,
                            json_string(meaning), last ? "" : ",");
      };
      col("t", "s",
          "the time stamp given to the controller (the log's " + log.header[kTime] +
              (opt->nominal_times ? ", as the nearest sample instant k Ts)" : ")"));
      col("setpoint", "m",
          streamed ? "the setpoint x1d the controller used (streamed from the log's " + log.header[kSetpoint] + ")"
                   : "the setpoint x1d the controller used (the scenario's built-in reference)");
      col("position", "m",
          "the position given to the controller (the log's " + log.header[kPosition] +
              (opt->adc ? ", through the scenario's position ADC)" : ")"));
      col("command", "mA", "the replayed controller's valve command");
      col("status", "1",
          "the controller's status code (ehs::rt::Status: 0 ok, 1 saturated, 2 recovered, 3 late, 4 early, "
          "5 disabled, < 0 the sample was rejected; docs/realtime-core.md)",
          !logged);
      if (logged) {
        col("logged_command", "mA", "the log's command (" + log.header[kCurrent] + ")");
        col("difference", "mA", "command - logged_command", true);
      }
      cols += "]}\n";

      std::string sj = "{\n";
      sj += fmt::format("  \"scenario\": {},\n  \"controller\": {},\n  \"log\": {},\n", json_string(s.name),
                        json_string(s.controller.type), json_string(opt->log));
      sj += fmt::format("  \"rows\": {},\n  \"time_first_s\": {},\n  \"time_last_s\": {},\n", log.rows.size(),
                        json_number(log.rows.front().v[kTime]), json_number(log.rows.back().v[kTime]));
      sj += fmt::format("  \"setpoint\": {},\n  \"adc\": {},\n  \"nominal_times\": {},\n  \"columns\": {{",
                        streamed ? "\"streamed\"" : "\"reference\"", opt->adc ? "true" : "false",
                        opt->nominal_times ? "true" : "false");
      bool first = true;
      for (std::size_t c = 0; c < lc.names.size(); ++c) {
        if (!log.index[c]) continue;
        sj += fmt::format("{}{}: {}", first ? "" : ", ", json_string(lc.names[c]), json_string(log.header[c]));
        first = false;
      }
      sj += "},\n  \"status_counts\": {";
      first = true;
      for (const auto& [name, n] : status_counts) {
        sj += fmt::format("{}{}: {}", first ? "" : ", ", json_string(name), n);
        first = false;
      }
      sj += "},\n";
      if (logged) {
        sj += fmt::format(
            "  \"logged_command\": {{\"compared_rows\": {}, \"max_abs_difference_mA\": {}, \"rms_difference_mA\": {}, "
            "\"max_relative_difference\": {}}}\n",
            compared, json_number(max_diff), json_number(compared > 0 ? std::sqrt(sum_sq / compared) : 0.0),
            json_number(max_rel));
      } else {
        sj += "  \"logged_command\": null\n";
      }
      sj += "}\n";

      io::publish_directory(opt->out, {io::OutputFile("replay.csv", std::move(csv)),
                                       io::OutputFile("replay.columns.json", std::move(cols)),
                                       io::OutputFile("summary.json", std::move(sj))});
      fmt::print("{}: replayed {} rows of {}{} -> {}\n", s.name, log.rows.size(), opt->log,
                 logged ? fmt::format(", max |command - logged| {:.3g} mA", max_diff) : "", opt->out);
      // A replay in which the controller took no sample, or gave a non-finite output, went badly:
      // exit 3 (README.md, exit codes); the result is written for the diagnosis.
      if (accepted == 0) {
        fmt::print(stderr, "ehs: replay of {}: the controller rejected every sample (status counts in {}/summary.json)\n",
                   opt->log, opt->out);
        return kExitDiverged;
      }
      if (non_finite > 0) {
        fmt::print(stderr, "ehs: replay of {}: {} rows with a non-finite setpoint or command\n", opt->log, non_finite);
        return kExitDiverged;
      }
      return kExitOk;
    };
  });
}

}  // namespace ehs::app

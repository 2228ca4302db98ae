// SPDX-License-Identifier: BSD-3-Clause
// Reading an axis log (parse_axis_log, docs/identification.md) and identifying the axis from it
// (identify_axis); what is written from the result: identify_output.cpp.
#include "ehs/identify/identify.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>

#include "ehs/identify/model_two_chamber.hpp"
#include "ehs/scenario/log_csv.hpp"

namespace ehs::identify {

namespace {

[[noreturn]] void bad_log(const std::string& origin, const std::string& what) {
  throw IdentifyError(fmt::format("identify log {}: {}", origin, what));
}

}  // namespace

AxisLog parse_axis_log(const std::string& text, const std::string& origin) {
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) bad_log(origin, "is empty (a header row is required)");
  const std::vector<std::string_view> head = scenario::split_log_line(line);
  const char* wanted[] = {kLogTime, kLogCurrent, kLogPosition, kLogPressure, kLogPressureA, kLogPressureB};
  constexpr int kColumns = 6;
  std::optional<std::size_t> idx[kColumns];
  for (int c = 0; c < kColumns; ++c) {
    for (std::size_t i = 0; i < head.size(); ++i) {
      if (head[i] == wanted[c]) idx[c] = i;
    }
    if (c < 3 && !idx[c]) {
      bad_log(origin,
              fmt::format("line 1 (header): the required column '{}' is missing (required: {}, {}, {}; "
                          "optional: {}, {}, {})",
                          wanted[c], kLogTime, kLogCurrent, kLogPosition, kLogPressure, kLogPressureA,
                          kLogPressureB));
    }
  }
  AxisLog log;
  std::vector<double>* dest[] = {&log.t_s,           &log.current_mA,    &log.position_m,
                                 &log.load_pressure_Pa, &log.pressure_A_Pa, &log.pressure_B_Pa};
  std::size_t line_no = 1;
  double last_t = -INFINITY;
  while (std::getline(in, line)) {
    ++line_no;
    if (scenario::trim_field(line).empty()) continue;
    const std::vector<std::string_view> f = scenario::split_log_line(line);
    for (int c = 0; c < kColumns; ++c) {
      if (!idx[c]) continue;
      const std::size_t i = *idx[c];
      if (i >= f.size()) {
        bad_log(origin, fmt::format("line {}, column '{}': missing (the row has {} fields, the header {})",
                                    line_no, wanted[c], f.size(), head.size()));
      }
      const auto v = scenario::parse_log_number(f[i]);
      if (!v) {
        bad_log(origin, fmt::format("line {}, column '{}': '{}' is not a number", line_no, wanted[c],
                                    std::string(f[i].substr(0, 40))));
      }
      if (!std::isfinite(*v)) {
        bad_log(
            origin,
            fmt::format("line {}, column '{}': must be finite (got {}); identification needs every sample",
                        line_no, wanted[c], std::string(f[i].substr(0, 40))));
      }
      if (c == 0 && !(*v > last_t)) {
        bad_log(origin, fmt::format("line {}, column '{}': the time must increase strictly (got {} after {})",
                                    line_no, wanted[c], *v, last_t));
      }
      if (c == 0) last_t = *v;
      dest[c]->push_back(*v);
    }
  }
  if (log.t_s.empty()) bad_log(origin, "has no data row");
  // Nearly uniform sampling: the equation error's filters and the segments assume it.
  const double dt =
      (log.t_s.back() - log.t_s.front()) / std::max<double>(1.0, static_cast<double>(log.size() - 1));
  for (std::size_t k = 1; k < log.size(); ++k) {
    const double d = log.t_s[k] - log.t_s[k - 1];
    if (d > 10.0 * dt) {
      bad_log(origin,
              fmt::format("line {}, column '{}': a gap of {:.4g} s in the time stamps (the mean interval is "
                          "{:.4g} s); split the log at the gap",
                          k + 2, kLogTime, d, dt));
    }
  }
  return log;
}

AxisLog read_axis_log(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) bad_log(path, "cannot be read (no such file, or not readable)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_axis_log(ss.str(), path);
}

std::string axis_log_csv(const AxisLog& log) {
  const bool chambers = !log.pressure_A_Pa.empty() && !log.pressure_B_Pa.empty();
  std::string out = fmt::format("{},{},{}{}{}\n", kLogTime, kLogCurrent, kLogPosition,
                                log.has_pressure() ? std::string(",") + kLogPressure : "",
                                chambers ? fmt::format(",{},{}", kLogPressureA, kLogPressureB) : "");
  for (std::size_t k = 0; k < log.size(); ++k) {
    out += fmt::format("{:.10g},{:.12g},{:.12g}", log.t_s[k], log.current_mA[k], log.position_m[k]);
    if (log.has_pressure()) out += fmt::format(",{:.10g}", log.load_pressure_Pa[k]);
    if (chambers) out += fmt::format(",{:.10g},{:.10g}", log.pressure_A_Pa[k], log.pressure_B_Pa[k]);
    out += '\n';
  }
  return out;
}

Model6::Known known_of(const scenario::Scenario& s) {
  return {s.plant.Ap_m2, s.plant.Ps_Pa, s.friction, s.plant.area_ratio};
}

std::array<double, Model6::kGroups> nominal_groups(const scenario::Scenario& s) {
  return Model6::groups_of(s.plant, s.load.value_N);
}

Identification identify_axis(const AxisLog& log, const scenario::Scenario& s, const FitOptions& o,
                             const std::string& origin) {
  Identification id;
  id.scenario = s;
  id.log_origin = origin;
  id.fit_options = o;
  if (o.model == FitModel::TwoChamber) {
    if (auto e = o.validate(); !e.empty()) throw IdentifyError(e);
    using TC = ModelTwoChamber;
    const TC::Known known = TC::known_of(s);
    id.fit = fit_two_chamber(log, known, TC::groups_of(s.plant, s.true_plant, s.friction, s.load.value_N), o);
    std::array<double, TC::kGroups> g{};
    for (std::size_t k = 0; k < TC::kGroups; ++k) g[k] = id.fit.groups[k].value;
    id.identified = TC::scenario_of(g, s);
    id.identified.description = "identified (two-chamber model) from " + origin + ": " + s.description;
    if (auto e = id.identified.validate(); !e.empty()) {
      throw IdentifyError("identify: the estimate is not a valid two-chamber plant: " + e);
    }
    return id;
  }
  id.fit = fit_model6(log, known_of(s), nominal_groups(s), o);
  std::array<double, Model6::kGroups> g{};
  for (std::size_t k = 0; k < Model6::kGroups; ++k) g[k] = id.fit.groups[k].value;
  id.identified = s;
  id.identified.plant = Model6::plant_of(g, s.plant);
  id.identified.uncertainty = sim::Uncertainty{};
  id.identified.load.kind = sim::LoadKind::Constant;
  id.identified.load.value_N = g[Model6::FL];
  id.identified.description = "identified from " + origin + ": " + s.description;
  if (auto e = id.identified.plant.validate("plant."); !e.empty()) {
    throw IdentifyError("identify: the estimate is not a valid plant: " + e);
  }
  return id;
}

}  // namespace ehs::identify

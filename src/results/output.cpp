// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/results/output.hpp"

#include "ehs/results/number_format.hpp"

#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <sstream>
#include <nlohmann/json.hpp>

#include "ehs/results/json_text.hpp"
#include "ehs/scenario/controllers.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::results {

// ---------------------------------------------------------------------------------------------
// trace.csv

std::string trace_csv_header(std::size_t columns) {
  std::string header;
  for (std::size_t i = 0; i < columns; ++i) {
    header += sim::kTraceColumns[i];
    header += i + 1 < columns ? ',' : '\n';
  }
  return header;
}

char* format_trace_row(char* p, const sim::TraceRow& r, std::size_t columns) noexcept {
  // Columns often repeat a value of the same row (continuous: z1 = y = x1, z2 = x2): a value with
  // the same bits as an earlier column's is copied from there instead of formatted again.
  std::uint64_t bits[sim::kTraceColumnCount];
  char* at[sim::kTraceColumnCount];
  std::size_t len[sim::kTraceColumnCount];
  for (std::size_t i = 0; i < columns; ++i) {
    const double v = sim::trace_value(r, i);
    bits[i] = std::bit_cast<std::uint64_t>(v);
    at[i] = p;
    std::size_t j = 0;
    while (j < i && bits[j] != bits[i]) ++j;
    if (j < i) {
      std::memcpy(p, at[j], len[j]);
      p += len[j];
    } else {
      p = format_g10(p, v);  // "%.10g" (number_format.hpp)
    }
    len[i] = static_cast<std::size_t>(p - at[i]);
    *p++ = i + 1 < columns ? ',' : '\n';
  }
  return p;
}

void write_trace_csv(const std::vector<sim::TraceRow>& trace, ByteSink& out, std::size_t columns) {
  out.write(trace_csv_header(columns));
  constexpr std::size_t kChunk = std::size_t{1} << 16;
  std::vector<char> buf(kChunk + kTraceRowMaxChars);
  char* const begin = buf.data();
  char* p = begin;
  for (const auto& r : trace) {
    p = format_trace_row(p, r, columns);
    if (static_cast<std::size_t>(p - begin) >= kChunk) {
      out.write({begin, static_cast<std::size_t>(p - begin)});
      p = begin;
    }
  }
  if (p != begin) out.write({begin, static_cast<std::size_t>(p - begin)});
}

namespace {
class StringSink final : public ByteSink {
 public:
  std::string text;
  void write(std::string_view b) override { text.append(b); }
};
}  // namespace

std::string trace_csv(const std::vector<sim::TraceRow>& trace, std::size_t columns) {
  StringSink s;
  write_trace_csv(trace, s, columns);
  return std::move(s.text);
}

std::string JsonObject::dump() const {
  nlohmann::json t;  // keys sorted
  for (const auto& [k, v] : numbers) {
    // JSON has no inf/nan: a non-finite number is left out (docs/outputs.md).
    if (std::isfinite(v)) t[k] = v;
  }
  for (const auto& [k, v] : strings) t[k] = v;
  return json_text(t);
}

JsonObject metrics_json(const analysis::TrackingMetrics& m, const sim::RunStats& stats, const scenario::Scenario& s,
                        double wall_time_s) {
  JsonObject j;
  j.strings = {{"scenario", s.name}, {"controller_label", std::string(scenario::controller(s.controller.type).label)}};
  j.numbers = {{"peak_error_m", m.peak_error_m},
               {"steady_peak_error_m", m.steady_peak_error_m},
               {"rms_error_m", m.rms_error_m},
               {"steady_rms_error_m", m.steady_rms_error_m},
               {"max_abs_current_mA", m.max_abs_current_mA},
               {"current_total_variation_mA", m.current_total_variation_mA},
               {"duration_s", m.duration_s},
               {"integrator_steps", static_cast<double>(stats.steps)},
               {"rhs_evaluations", static_cast<double>(stats.rhs_evaluations)},
               {"wall_time_s", wall_time_s}};
  return j;
}

std::string keys_json() {
  nlohmann::json arr = nlohmann::json::array();
  for (const auto& k : scenario::scenario_keys()) {
    nlohmann::json t{{"key", k.key},         {"unit", k.unit},   {"rule", k.rule},           {"meaning", k.meaning},
                     {"default", k.default_value}, {"kind", k.kind}, {"lo_closed", k.lo_closed}, {"hi_closed", k.hi_closed},
                     {"allow_inf", k.allow_inf}, {"text_rule", k.text_rule}, {"choices", k.choices}};
    // JSON has no infinity: an absent bound is left out.
    if (std::isfinite(k.lo)) t["lo"] = k.lo;
    if (std::isfinite(k.hi)) t["hi"] = k.hi;
    arr.push_back(std::move(t));
  }
  return json_text(arr);
}

}  // namespace ehs::results

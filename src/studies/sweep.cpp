// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/studies/sweep.hpp"

#include <fmt/format.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <limits>
#include <sstream>

#include "ehs/analysis/phase_lag.hpp"
#include "ehs/analysis/tune.hpp"
#include "ehs/results/csv.hpp"
#include "ehs/studies/design.hpp"
#include "ehs/studies/parallel.hpp"
#include "ehs/studies/runner.hpp"
#include "ehs/sim/run_budget.hpp"

namespace ehs::studies {

std::vector<double> parse_sweep_values(const std::string& text, const std::string& option) {
  auto number = [&](const std::string& s) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(s, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != s.size() || s.empty() || !std::isfinite(v)) {
      throw scenario::ScenarioError(fmt::format("{}: '{}' is not a finite number (expected v1,v2,.. or start:stop:n[:log])", option, s));
    }
    return v;
  };
  std::vector<std::string> parts;
  std::vector<double> out;
  if (text.find(':') != std::string::npos) {
    std::stringstream ss(text);
    for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
    if (parts.size() < 3 || parts.size() > 4 || (parts.size() == 4 && parts[3] != "log")) {
      throw scenario::ScenarioError(option + ": a range is start:stop:n or start:stop:n:log, got '" + text + "'");
    }
    const double a = number(parts[0]), b = number(parts[1]), nn = number(parts[2]);
    if (nn < 2 || nn > 10000 || nn != std::floor(nn)) throw scenario::ScenarioError(option + ": n must be a whole number in [2, 10000]");
    const bool lg = parts.size() == 4;
    if (lg && !(a > 0 && b > 0)) throw scenario::ScenarioError(option + ": a log range needs start and stop > 0");
    const auto n = static_cast<int>(nn);
    for (int i = 0; i < n; ++i) {
      const double f = static_cast<double>(i) / (n - 1);
      out.push_back(lg ? a * std::pow(b / a, f) : a + (b - a) * f);
    }
    return out;
  }
  std::stringstream ss(text);
  for (std::string p; std::getline(ss, p, ',');) out.push_back(number(p));
  if (out.empty()) throw scenario::ScenarioError(option + ": give at least one value");
  return out;
}

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw scenario::ScenarioError(fmt::format("{}: cannot open scenario file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

SweepPoint run_point(const std::string& text, const std::string& file, std::vector<scenario::Override> o) {
  SweepPoint p;
  try {
    const scenario::Scenario s = scenario::parse_scenario(text, file, o);
    const RunOutcome r = run_scenario(s);
    std::string warning;
    p.check_verdict = run_check_verdict(s, r.result, warning);  // as `ehs run` (docs/design-tools.md)
    p.metrics = r.metrics;
    p.k1 = s.controller.gains.k1;
    p.k2 = s.controller.gains.k2;
    p.phase_lag_s = std::numeric_limits<double>::quiet_NaN();
    if (s.reference.kind == rt::ReferenceKind::Sine && s.reference.frequency_Hz > 0) {
      p.reference_frequency_Hz = s.reference.frequency_Hz;
      p.reference_amplitude_m = s.reference.amplitude_m;
      if (r.result.status == sim::RunStatus::Completed) {
        std::vector<double> t, ref, y;
        const double half = r.result.trace.back().t / 2.0;
        for (const auto& row : r.result.trace) {
          if (row.t < half) continue;
          t.push_back(row.t);
          ref.push_back(row.x1d);
          y.push_back(row.x1);
        }
        analysis::PhaseLagOptions po;
        po.max_lag_s = std::min(0.25 / s.reference.frequency_Hz, 0.4 * (t.back() - t.front()));
        try {
          p.phase_lag_s = analysis::phase_lag_s(t, ref, y, po);
        } catch (const std::invalid_argument&) {
        }
      }
    }
    if (r.result.status == sim::RunStatus::Diverged) {
      p.outcome = DrawOutcome::Diverged;
      p.message = r.result.message;
    }
  } catch (const scenario::ScenarioError& e) {
    p.outcome = DrawOutcome::Refused;
    p.message = e.what();
  }
  return p;
}

}  // namespace

SweepResult run_sweep(const std::string& file, const std::vector<scenario::Override>& base, const std::string& key,
                      const std::vector<double>& values, const std::string& key2, const std::vector<double>& values2,
                      unsigned threads) {
  SweepResult r;
  r.file = file;
  r.key = key;
  r.key2 = key2;
  r.base_overrides = base;
  const std::string text = read_text(file);
  const scenario::Scenario s = scenario::parse_scenario(text, file, base);
  (void)scenario_number(s, key);  // a numeric key, or a message naming it
  if (!key2.empty()) (void)scenario_number(s, key2);
  if (!key2.empty() && key2 == key) {
    throw scenario::ScenarioError(fmt::format("--key2 {}: the same key as --key (a grid needs two different keys)", key2));
  }
  if (values.empty()) throw scenario::ScenarioError("--values: give at least one value");
  if (!key2.empty() && values2.empty()) throw scenario::ScenarioError("--values2: give at least one value");
  for (const auto* vs : {&values, &values2}) {
    for (double v : *vs) {
      if (!std::isfinite(v)) {
        throw scenario::ScenarioError(fmt::format("{}: '{}' is not a finite number", vs == &values ? "--values" : "--values2", v));
      }
    }
  }
  const std::vector<double> v2 = key2.empty() ? std::vector<double>{0.0} : values2;
  for (double b : v2) {
    for (double a : values) {
      SweepPoint p;
      p.value = a;
      p.value2 = b;
      r.points.push_back(p);
    }
  }
  ParallelOptions po;
  po.threads = threads;
  po.stop_on_request = true;  // an interrupted host call
  parallel_for(r.points.size(), po, [&](std::size_t i) {
    std::vector<scenario::Override> o = base;
    o.push_back({key, exact(r.points[i].value)});
    if (!key2.empty()) o.push_back({key2, exact(r.points[i].value2)});
    SweepPoint p = run_point(text, file, o);
    p.value = r.points[i].value;
    p.value2 = r.points[i].value2;
    r.points[i] = p;
  });
  return r;
}

std::vector<results::OutputFile> sweep_files(const SweepResult& r) {
  const bool two = !r.key2.empty();
  results::CsvWriter csv;
  csv.cell(r.key);
  if (two) csv.cell(r.key2);
  for (const char* h : {"steady_peak_error_m", "peak_error_m", "rms_error_m", "steady_rms_error_m", "max_abs_current_mA",
                        "phase_lag_s", "phase_lag_deg", "error_to_amplitude", "sensitivity_27_normalised", "check_verdict",
                        "outcome", "message"}) {
    csv.cell(h);
  }
  csv.end_row();
  std::string md = fmt::format("# Sweep of {}{} on {}\n\n| {}{} | steady peak [um] | RMS [um] | max current [mA] | phase lag [deg] "
                               "| e / A | k1 k2 abs(E1/E3)(jw) of (27) | outcome |\n|---|{}---|---|---|---|---|---|---|\n",
                               r.key, two ? " and " + r.key2 : "", r.file, r.key, two ? " | " + r.key2 : "", two ? "---|" : "");
  for (const auto& p : r.points) {
    const double f = p.reference_frequency_Hz;
    const double lag_deg = 360.0 * f * p.phase_lag_s;
    const double ratio = p.reference_amplitude_m > 0 ? p.metrics.steady_peak_error_m / p.reference_amplitude_m
                                                     : std::numeric_limits<double>::quiet_NaN();
    // (27) E1/E3 normalised to 1 at DC: k1 k2 / |(jw)^2 + (k1 + k2) jw + k1 k2|.
    const double sens = f > 0 && p.k1 > 0 ? std::abs(analysis::sensitivity(p.k1, p.k2, 2.0 * 3.14159265358979323846 * f)) * p.k1 * p.k2
                                          : std::numeric_limits<double>::quiet_NaN();
    const bool ran = p.outcome != DrawOutcome::Refused;
    auto num = [&](double v) { return ran && std::isfinite(v) ? exact(v) : std::string(); };
    csv.cell(exact(p.value));
    if (two) csv.cell(exact(p.value2));
    for (double v : {p.metrics.steady_peak_error_m, p.metrics.peak_error_m, p.metrics.rms_error_m,
                     p.metrics.steady_rms_error_m, p.metrics.max_abs_current_mA, p.phase_lag_s, lag_deg, ratio, sens}) {
      csv.cell(num(v));
    }
    csv.cell(p.check_verdict).cell(outcome_name(p.outcome)).cell(p.message).end_row();
    md += fmt::format("| {}{} | {:.4g} | {:.4g} | {:.4g} | {:.3g} | {:.3g} | {:.3g} | {} |\n", p.value,
                      two ? fmt::format(" | {}", p.value2) : std::string(), p.metrics.steady_peak_error_m * 1e6,
                      p.metrics.rms_error_m * 1e6, p.metrics.max_abs_current_mA, lag_deg, ratio, sens,
                      outcome_name(p.outcome));
  }
  return {{"sweep.csv", csv.take()}, {"sweep.md", md}};
}

}  // namespace ehs::studies

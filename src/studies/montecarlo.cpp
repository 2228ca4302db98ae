// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/studies/montecarlo.hpp"
#include "ehs/sim/run_budget.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "ehs/results/csv.hpp"
#include "ehs/results/json_text.hpp"
#include "ehs/studies/parallel.hpp"
#include "ehs/studies/runner.hpp"

namespace ehs::studies {

const char* outcome_name(DrawOutcome o) noexcept {
  switch (o) {
    case DrawOutcome::Ok: return "ok";
    case DrawOutcome::Diverged: return "diverged";
    case DrawOutcome::Refused: return "refused";
  }
  return "unknown";
}

namespace {

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw scenario::ScenarioError(fmt::format("{}: cannot open scenario file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

DrawResult run_one(const std::string& text, const std::string& file, const std::vector<scenario::Override>& overrides,
                   bool keep_trace) {
  DrawResult d;
  try {
    const scenario::Scenario s = scenario::parse_scenario(text, file, overrides);
    RunOptions ro;
    ro.keep_trace = keep_trace;  // metrics only, unless --traces
    RunOutcome o = run_scenario(s, ro);
    d.metrics = o.metrics;
    if (o.result.status == sim::RunStatus::Diverged) {
      d.outcome = DrawOutcome::Diverged;
      d.message = o.result.message;
    }
    if (keep_trace) d.trace = std::move(o.result.trace);
  } catch (const scenario::ScenarioError& e) {
    d.outcome = DrawOutcome::Refused;
    d.message = e.what();
  }
  return d;
}

}  // namespace

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double pos = q / 100.0 * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

std::vector<scenario::Override> draw_overrides(const MonteCarloResult& r, const DrawResult& d) {
  std::vector<scenario::Override> o = r.base_overrides;
  const std::vector<scenario::Override> x = as_overrides(r.box, d.values);
  o.insert(o.end(), x.begin(), x.end());
  return o;
}

MonteCarloResult run_montecarlo(const std::string& file, const std::vector<scenario::Override>& base_overrides,
                                const MonteCarloOptions& o) {
  MonteCarloResult r;
  r.file = file;
  r.base_overrides = base_overrides;
  const std::string text = read_file(file);
  const scenario::Scenario base = scenario::parse_scenario(text, file, base_overrides);
  r.box = parse_montecarlo_box(text, file, base);
  r.threads = std::max(1u, o.threads);
  const auto t0 = std::chrono::steady_clock::now();
  r.nominal = run_one(text, file, base_overrides, false);
  r.draws.resize(o.runs);
  for (std::size_t i = 0; i < o.runs; ++i) {
    r.draws[i].index = i;
    r.draws[i].values = draw_values(r.box, o.seed, i);
  }
  ParallelOptions po;
  po.threads = r.threads;
  po.progress = o.progress;
  parallel_for(o.runs, po, [&](std::size_t i) {
    DrawResult d = run_one(text, file, draw_overrides(r, r.draws[i]), o.keep_traces);
    d.index = i;
    d.values = std::move(r.draws[i].values);
    r.draws[i] = std::move(d);
  });
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

namespace {

struct MetricDef {
  const char* name;
  double analysis::TrackingMetrics::*member;
};
constexpr MetricDef kMetrics[] = {{"steady_peak_error_m", &analysis::TrackingMetrics::steady_peak_error_m},
                                  {"peak_error_m", &analysis::TrackingMetrics::peak_error_m},
                                  {"rms_error_m", &analysis::TrackingMetrics::rms_error_m},
                                  {"steady_rms_error_m", &analysis::TrackingMetrics::steady_rms_error_m},
                                  {"max_abs_current_mA", &analysis::TrackingMetrics::max_abs_current_mA}};

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
  const auto n = static_cast<double>(x.size());
  if (x.size() < 3) return 0.0;
  double mx = 0, my = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    mx += x[i];
    my += y[i];
  }
  mx /= n;
  my /= n;
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sxy += (x[i] - mx) * (y[i] - my);
    sxx += (x[i] - mx) * (x[i] - mx);
    syy += (y[i] - my) * (y[i] - my);
  }
  return sxx > 0 && syy > 0 ? sxy / std::sqrt(sxx * syy) : 0.0;
}

std::string runs_csv(const MonteCarloResult& r) {
  results::CsvWriter csv;
  csv.cell("draw");
  for (const auto& rg : r.box.ranges) csv.cell(rg.key);
  for (const auto& m : kMetrics) csv.cell(m.name);
  csv.cell("outcome").cell("message").end_row();
  for (const auto& d : r.draws) {
    csv.cell(fmt::format("{}", d.index));
    for (double v : d.values) csv.cell(exact(v));
    for (const auto& m : kMetrics) csv.cell(d.outcome == DrawOutcome::Refused ? std::string() : exact(d.metrics.*m.member));
    csv.cell(outcome_name(d.outcome)).cell(d.message).end_row();
  }
  return csv.take();
}

/// Statistics over the draws that completed: counts, columns, influence, the ten worst.
struct Summary {
  std::size_t counts[3] = {0, 0, 0};  ///< by DrawOutcome
  std::vector<const DrawResult*> ok;
  /// (correlation of a range's value with log(steady peak error), range index), strongest first
  std::vector<std::pair<double, std::size_t>> influence;
  std::vector<const DrawResult*> worst;  ///< the ten worst completed by steady peak error
  [[nodiscard]] std::vector<double> column(double analysis::TrackingMetrics::*m) const {
    std::vector<double> v;
    for (const auto* d : ok) v.push_back(d->metrics.*m);
    return v;
  }
};

Summary summarise(const MonteCarloResult& r) {
  Summary s;
  for (const auto& d : r.draws) {
    ++s.counts[static_cast<int>(d.outcome)];
    if (d.outcome == DrawOutcome::Ok) s.ok.push_back(&d);
  }
  std::vector<double> y;
  for (const auto* d : s.ok) y.push_back(std::log(std::max(d->metrics.steady_peak_error_m, 1e-12)));
  for (std::size_t j = 0; j < r.box.ranges.size(); ++j) {
    std::vector<double> x;
    for (const auto* d : s.ok) x.push_back(d->values[j]);
    s.influence.emplace_back(pearson(x, y), j);
  }
  std::sort(s.influence.begin(), s.influence.end(), [](auto a, auto b) { return std::abs(a.first) > std::abs(b.first); });
  s.worst = s.ok;
  std::sort(s.worst.begin(), s.worst.end(), [](auto a, auto b) {
    return a->metrics.steady_peak_error_m != b->metrics.steady_peak_error_m
               ? a->metrics.steady_peak_error_m > b->metrics.steady_peak_error_m
               : a->index < b->index;
  });
  if (s.worst.size() > 10) s.worst.resize(10);
  return s;
}

double max_of(const std::vector<double>& v) { return v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end()); }

std::string summary_json(const MonteCarloResult& r, const Summary& s) {
  using J = nlohmann::ordered_json;  // a non-finite number is written as null (nlohmann-json's rule)
  J js = {{"file", r.file},
          {"runs", r.draws.size()},
          {"threads", r.threads},
          {"wall_time_s", r.wall_time_s},
          {"outcomes", {{"ok", s.counts[0]}, {"diverged", s.counts[1]}, {"refused", s.counts[2]}}},
          {"nominal", {{"outcome", outcome_name(r.nominal.outcome)},
                       {"steady_peak_error_m", r.nominal.metrics.steady_peak_error_m},
                       {"rms_error_m", r.nominal.metrics.rms_error_m},
                       {"max_abs_current_mA", r.nominal.metrics.max_abs_current_mA}}}};
  for (const auto& [name, m] : {std::pair<const char*, double analysis::TrackingMetrics::*>{
                                    "steady_peak_error_m", &analysis::TrackingMetrics::steady_peak_error_m},
                                {"rms_error_m", &analysis::TrackingMetrics::rms_error_m},
                                {"max_abs_current_mA", &analysis::TrackingMetrics::max_abs_current_mA}}) {
    const auto v = s.column(m);
    js[name] = {{"p50", percentile(v, 50)}, {"p90", percentile(v, 90)}, {"p99", percentile(v, 99)}, {"max", max_of(v)}};
  }
  J box = J::array(), influence = J::array();
  for (const auto& g : r.box.ranges) {
    box.push_back({{"key", g.key},
                   {"distribution", g.distribution == Distribution::Uniform ? "uniform" : "normal"},
                   {"center", g.center},
                   {"width", g.width}});
  }
  for (const auto& [corr, j] : s.influence) {
    influence.push_back({{"key", r.box.ranges[j].key}, {"correlation_with_log_steady_peak", corr}});
  }
  js["box"] = std::move(box);
  js["influence"] = std::move(influence);
  return results::json_text(js);
}

std::string summary_md(const MonteCarloResult& r, const Summary& s) {
  const std::string dir = "replay";
  std::string md = fmt::format("# Monte Carlo: {}\n\n{} draws on {} threads in {:.2f} s; ok {}, diverged {}, refused {}.\n\n",
                               r.file, r.draws.size(), r.threads, r.wall_time_s, s.counts[0], s.counts[1], s.counts[2]);
  md += fmt::format("Nominal (the scenario as given): steady peak error {:.4g} um ({}).\n\n",
                    r.nominal.metrics.steady_peak_error_m * 1e6, outcome_name(r.nominal.outcome));
  md += "| metric | p50 | p90 | p99 | max |\n|---|---|---|---|---|\n";
  for (const auto& [name, m, scale, unit] :
       {std::tuple<const char*, double analysis::TrackingMetrics::*, double, const char*>{
            "steady peak error", &analysis::TrackingMetrics::steady_peak_error_m, 1e6, "um"},
        {"RMS error", &analysis::TrackingMetrics::rms_error_m, 1e6, "um"},
        {"peak current", &analysis::TrackingMetrics::max_abs_current_mA, 1.0, "mA"}}) {
    const auto v = s.column(m);
    md += fmt::format("| {} [{}] | {:.4g} | {:.4g} | {:.4g} | {:.4g} |\n", name, unit, percentile(v, 50) * scale,
                      percentile(v, 90) * scale, percentile(v, 99) * scale, max_of(v) * scale);
  }
  md += "\nMost influential (correlation of the value with log steady peak error):";
  const std::size_t shown = std::min<std::size_t>(5, s.influence.size());
  for (std::size_t j = 0; j < shown; ++j) {
    md += fmt::format(" {} {:+.2f}{}", r.box.ranges[s.influence[j].second].key, s.influence[j].first,
                      j + 1 < shown ? "," : ".");
  }
  md += "\n\n## Diverged draws\n\n";
  if (s.counts[1] == 0) md += "None.\n";
  for (const auto& d : r.draws) {
    if (d.outcome != DrawOutcome::Diverged) continue;
    md += fmt::format("- draw {}: {}\n\n      {}\n\n", d.index, d.message,
                      replay_line(r.file, draw_overrides(r, d), fmt::format("{}/{}", dir, d.index)));
  }
  md += "\n## The ten worst completed draws (steady peak error)\n\n";
  for (const auto* d : s.worst) {
    md += fmt::format("- draw {}: {:.4g} um\n\n      {}\n\n", d->index, d->metrics.steady_peak_error_m * 1e6,
                      replay_line(r.file, draw_overrides(r, *d), fmt::format("{}/{}", dir, d->index)));
  }
  if (s.counts[2] > 0) {
    md += "\n## Refused draws\n\n";
    for (const auto& d : r.draws) {
      if (d.outcome == DrawOutcome::Refused) md += fmt::format("- draw {}: {}\n", d.index, d.message);
    }
  }
  return md;
}

}  // namespace

std::vector<results::OutputFile> montecarlo_files(const MonteCarloResult& r) {
  const Summary s = summarise(r);
  std::vector<results::OutputFile> files{{"runs.csv", runs_csv(r)},
                                         {"summary.json", summary_json(r, s)},
                                         {"summary.md", summary_md(r, s)}};
  for (const auto& d : r.draws) {
    if (!d.trace.empty()) files.push_back({fmt::format("traces/draw_{}.csv", d.index), results::trace_csv(d.trace)});
  }
  return files;
}

}  // namespace ehs::studies

namespace ehs::studies {

MonteCarloResult run_montecarlo_text(const std::string& text, const std::string& origin,
                                     const std::vector<scenario::Override>& base_overrides, const MonteCarloOptions& o,
                                     std::uint64_t first, bool with_nominal) {
  MonteCarloResult r;
  r.file = origin;
  r.base_overrides = base_overrides;
  const scenario::Scenario base = scenario::parse_scenario(text, origin, base_overrides);
  r.box = parse_montecarlo_box(text, origin, base);
  r.threads = std::max(1u, o.threads);
  const auto t0 = std::chrono::steady_clock::now();
  if (with_nominal) r.nominal = run_one(text, origin, base_overrides, false);
  r.draws.resize(o.runs);
  for (std::size_t k = 0; k < o.runs; ++k) {
    r.draws[k].index = first + k;
    r.draws[k].values = draw_values(r.box, o.seed, first + k);
  }
  ParallelOptions po;
  po.threads = r.threads;
  po.stop_on_request = true;  // an interrupted host call
  parallel_for(o.runs, po, [&](std::size_t k) {
    DrawResult d = run_one(text, origin, draw_overrides(r, r.draws[k]), o.keep_traces);
    d.index = first + k;
    d.values = std::move(r.draws[k].values);
    r.draws[k] = std::move(d);
  });
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace ehs::studies

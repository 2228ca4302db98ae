// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/studies/montecarlo.hpp"
#include "ehs/sim/run_budget.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <thread>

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
  std::atomic<std::size_t> next{0}, done{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < o.runs; i = next++) {
      DrawResult d = run_one(text, file, draw_overrides(r, r.draws[i]), o.keep_traces);
      d.index = i;
      d.values = std::move(r.draws[i].values);
      r.draws[i] = std::move(d);
      ++done;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < r.threads; ++t) pool.emplace_back(worker);
  if (o.progress) {
    // The calling thread reports progress while the pool works, then joins the work itself.
    std::thread reporter;
    std::atomic<bool> stop{false};
    reporter = std::thread([&] {
      while (!stop.load()) {
        o.progress(done.load(), o.runs);
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
      }
    });
    worker();
    for (auto& t : pool) t.join();
    stop = true;
    reporter.join();
    o.progress(done.load(), o.runs);
  } else {
    worker();
    for (auto& t : pool) t.join();
  }
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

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

std::string jnum(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string("null"); }

}  // namespace

std::vector<results::OutputFile> montecarlo_files(const MonteCarloResult& r) {
  std::vector<results::OutputFile> files;
  // runs.csv
  std::string csv = "draw";
  for (const auto& rg : r.box.ranges) csv += "," + rg.key;
  for (const auto& m : kMetrics) csv += std::string(",") + m.name;
  csv += ",outcome,message\n";
  for (const auto& d : r.draws) {
    csv += fmt::format("{}", d.index);
    for (double v : d.values) csv += "," + exact(v);
    for (const auto& m : kMetrics) {
      csv += "," + (d.outcome == DrawOutcome::Refused ? std::string() : exact(d.metrics.*m.member));
    }
    csv += std::string(",") + outcome_name(d.outcome) + "," + csv_field(d.message) + "\n";
  }
  files.push_back({"runs.csv", csv});

  // Statistics over the draws that completed.
  std::size_t counts[3] = {0, 0, 0};
  for (const auto& d : r.draws) ++counts[static_cast<int>(d.outcome)];
  std::vector<const DrawResult*> ok;
  for (const auto& d : r.draws) {
    if (d.outcome == DrawOutcome::Ok) ok.push_back(&d);
  }
  auto column = [&](double analysis::TrackingMetrics::*m) {
    std::vector<double> v;
    for (const auto* d : ok) v.push_back(d->metrics.*m);
    return v;
  };
  // Influence: correlation of each range's value with log(steady peak error), completed draws.
  std::vector<std::pair<double, std::size_t>> infl;
  {
    std::vector<double> y;
    for (const auto* d : ok) y.push_back(std::log(std::max(d->metrics.steady_peak_error_m, 1e-12)));
    for (std::size_t j = 0; j < r.box.ranges.size(); ++j) {
      std::vector<double> x;
      for (const auto* d : ok) x.push_back(d->values[j]);
      infl.emplace_back(pearson(x, y), j);
    }
    std::sort(infl.begin(), infl.end(), [](auto a, auto b) { return std::abs(a.first) > std::abs(b.first); });
  }
  // The ten worst by steady peak error (diverged ones listed separately).
  std::vector<const DrawResult*> worst = ok;
  std::sort(worst.begin(), worst.end(), [](auto a, auto b) {
    return a->metrics.steady_peak_error_m != b->metrics.steady_peak_error_m
               ? a->metrics.steady_peak_error_m > b->metrics.steady_peak_error_m
               : a->index < b->index;
  });
  if (worst.size() > 10) worst.resize(10);

  std::string js = "{\n";
  js += fmt::format("  \"file\": \"{}\",\n  \"runs\": {},\n  \"threads\": {},\n  \"wall_time_s\": {},\n", r.file,
                    r.draws.size(), r.threads, jnum(r.wall_time_s));
  js += fmt::format("  \"outcomes\": {{\"ok\": {}, \"diverged\": {}, \"refused\": {}}},\n", counts[0], counts[1], counts[2]);
  js += fmt::format("  \"nominal\": {{\"outcome\": \"{}\", \"steady_peak_error_m\": {}, \"rms_error_m\": {}, "
                    "\"max_abs_current_mA\": {}}},\n",
                    outcome_name(r.nominal.outcome), jnum(r.nominal.metrics.steady_peak_error_m),
                    jnum(r.nominal.metrics.rms_error_m), jnum(r.nominal.metrics.max_abs_current_mA));
  for (const auto& [name, m] : {std::pair<const char*, double analysis::TrackingMetrics::*>{
                                    "steady_peak_error_m", &analysis::TrackingMetrics::steady_peak_error_m},
                                {"rms_error_m", &analysis::TrackingMetrics::rms_error_m},
                                {"max_abs_current_mA", &analysis::TrackingMetrics::max_abs_current_mA}}) {
    const auto v = column(m);
    js += fmt::format("  \"{}\": {{\"p50\": {}, \"p90\": {}, \"p99\": {}, \"max\": {}}},\n", name, jnum(percentile(v, 50)),
                      jnum(percentile(v, 90)), jnum(percentile(v, 99)),
                      jnum(v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end())));
  }
  js += "  \"box\": [";
  for (std::size_t j = 0; j < r.box.ranges.size(); ++j) {
    const auto& g = r.box.ranges[j];
    js += fmt::format("{}{{\"key\": \"{}\", \"distribution\": \"{}\", \"center\": {}, \"width\": {}}}", j ? ", " : "", g.key,
                      g.distribution == Distribution::Uniform ? "uniform" : "normal", jnum(g.center), jnum(g.width));
  }
  js += "],\n  \"influence\": [";
  for (std::size_t j = 0; j < infl.size(); ++j) {
    js += fmt::format("{}{{\"key\": \"{}\", \"correlation_with_log_steady_peak\": {}}}", j ? ", " : "",
                      r.box.ranges[infl[j].second].key, jnum(infl[j].first));
  }
  js += "]\n}\n";
  files.push_back({"summary.json", js});

  // summary.md
  const std::string dir = "replay";
  std::string md = fmt::format("# Monte Carlo: {}\n\n{} draws on {} threads in {:.2f} s; ok {}, diverged {}, refused {}.\n\n",
                               r.file, r.draws.size(), r.threads, r.wall_time_s, counts[0], counts[1], counts[2]);
  md += fmt::format("Nominal (the scenario as given): steady peak error {:.4g} um ({}).\n\n",
                    r.nominal.metrics.steady_peak_error_m * 1e6, outcome_name(r.nominal.outcome));
  md += "| metric | p50 | p90 | p99 | max |\n|---|---|---|---|---|\n";
  for (const auto& [name, m, scale, unit] :
       {std::tuple<const char*, double analysis::TrackingMetrics::*, double, const char*>{
            "steady peak error", &analysis::TrackingMetrics::steady_peak_error_m, 1e6, "um"},
        {"RMS error", &analysis::TrackingMetrics::rms_error_m, 1e6, "um"},
        {"peak current", &analysis::TrackingMetrics::max_abs_current_mA, 1.0, "mA"}}) {
    const auto v = column(m);
    md += fmt::format("| {} [{}] | {:.4g} | {:.4g} | {:.4g} | {:.4g} |\n", name, unit, percentile(v, 50) * scale,
                      percentile(v, 90) * scale, percentile(v, 99) * scale,
                      (v.empty() ? std::nan("") : *std::max_element(v.begin(), v.end())) * scale);
  }
  md += "\nMost influential (correlation of the value with log steady peak error):";
  for (std::size_t j = 0; j < std::min<std::size_t>(5, infl.size()); ++j) {
    md += fmt::format(" {} {:+.2f}{}", r.box.ranges[infl[j].second].key, infl[j].first, j + 1 < std::min<std::size_t>(5, infl.size()) ? "," : ".");
  }
  md += "\n\n## Diverged draws\n\n";
  if (counts[1] == 0) md += "None.\n";
  for (const auto& d : r.draws) {
    if (d.outcome != DrawOutcome::Diverged) continue;
    md += fmt::format("- draw {}: {}\n\n      {}\n\n", d.index, d.message,
                      replay_line(r.file, draw_overrides(r, d), fmt::format("{}/{}", dir, d.index)));
  }
  md += "\n## The ten worst completed draws (steady peak error)\n\n";
  for (const auto* d : worst) {
    md += fmt::format("- draw {}: {:.4g} um\n\n      {}\n\n", d->index, d->metrics.steady_peak_error_m * 1e6,
                      replay_line(r.file, draw_overrides(r, *d), fmt::format("{}/{}", dir, d->index)));
  }
  if (counts[2] > 0) {
    md += "\n## Refused draws\n\n";
    for (const auto& d : r.draws) {
      if (d.outcome == DrawOutcome::Refused) md += fmt::format("- draw {}: {}\n", d.index, d.message);
    }
  }
  files.push_back({"summary.md", md});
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
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t k = next++; k < o.runs; k = next++) {
      if (sim::stop_requested().load(std::memory_order_relaxed)) break;  // an interrupted host call
      DrawResult d = run_one(text, origin, draw_overrides(r, r.draws[k]), o.keep_traces);
      d.index = first + k;
      d.values = std::move(r.draws[k].values);
      r.draws[k] = std::move(d);
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < r.threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  r.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace ehs::studies

// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/studies/design.hpp"

#include <fmt/format.h>

#include <chrono>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <toml++/toml.h>

#include "ehs/results/json_text.hpp"
#include "ehs/sim/sensors.hpp"

namespace ehs::studies {

namespace {

bool is_uncertainty_key(const std::string& key) { return key.rfind("uncertainty.", 0) == 0; }

/// The default box: every plant parameter, the load and the friction of (33). Not the area ratio:
/// a cylinder's geometry is known from its drawing (and a double rod's is exactly 1).
std::vector<std::string> default_keys() {
  std::vector<std::string> k;
  model::PlantParams probe;
  param::for_each_number(probe, [&k](const param::Info& i, double&) {
    if (std::string_view(i.name) != "area_ratio") k.push_back("uncertainty." + std::string(i.name));
  });
  k.emplace_back("load.value_N");
  for (const char* f : {"friction.fv", "friction.fc", "friction.fs", "friction.cs"}) k.emplace_back(f);
  return k;
}

McRange make_range(const scenario::Scenario& s, const std::string& key, Distribution d, bool relative, double amount,
                   const toml::node* center_node, const std::string& where) {
  McRange r;
  r.key = key;
  r.distribution = d;
  if (center_node) {
    const auto c = center_node->value<double>();
    if (!c || !std::isfinite(*c)) throw scenario::ScenarioError(where + ".center: must be a finite number");
    r.center = *c;
  } else {
    r.center = is_uncertainty_key(key) ? 0.0 : scenario_number(s, key);
  }
  if (!std::isfinite(amount) || amount < 0.0) throw scenario::ScenarioError(where + ": the width must be finite and >= 0");
  r.width = (relative && !is_uncertainty_key(key)) ? amount * std::abs(r.center) : amount;
  return r;
}

double uniform01(std::mt19937_64& g) { return static_cast<double>(g() >> 11) * 0x1.0p-53; }

}  // namespace

std::string exact(double v) { return fmt::format("{}", v); }

std::string shell_quote(const std::string& s) {
  if (s.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789._-+=/:,") == std::string::npos) {
    return s;
  }
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}


double scenario_number(const scenario::Scenario& s, const std::string& key) {
  // Through the resolved scenario's TOML: one generic path for every key, no member reads.
  const toml::table t = toml::parse(to_toml(s));
  const toml::node_view<const toml::node> n = t.at_path(key);
  if (!n) throw scenario::ScenarioError(fmt::format("montecarlo: '{}' is not a scenario key", key));
  if (auto v = n.value<double>()) return *v;
  throw scenario::ScenarioError(fmt::format("montecarlo: '{}' is not a numeric key", key));
}

McBox parse_montecarlo_box(const std::string& toml_text, const std::string& origin, const scenario::Scenario& s) {
  toml::table root;
  try {
    root = toml::parse(toml_text, origin);
  } catch (const toml::parse_error& e) {
    throw scenario::ScenarioError(fmt::format("{}: TOML syntax error: {}", origin, e.description()));
  }
  McBox box;
  double default_rel = 0.2;
  const toml::table* mc = root["montecarlo"].as_table();
  const toml::table* ranges = nullptr;
  if (mc) {
    for (const auto& [k, node] : *mc) {
      const std::string key(k.str());
      if (key == "default_relative") {
        const auto v = node.value<double>();
        if (!v || !std::isfinite(*v) || *v < 0.0 || *v >= 1.0) {
          throw scenario::ScenarioError(origin + ": montecarlo.default_relative: must be a number in [0, 1)");
        }
        default_rel = *v;
      } else if (key == "ranges") {
        ranges = node.as_table();
        if (!ranges) throw scenario::ScenarioError(origin + ": montecarlo.ranges: must be a table of key = { ... }");
      } else {
        throw scenario::ScenarioError(origin + ": montecarlo." + key + ": unknown setting (default_relative, ranges)");
      }
    }
  }
  std::vector<std::string> listed;
  if (ranges) {
    for (const auto& [k, node] : *ranges) {
      const std::string key(k.str());
      const std::string where = origin + ": montecarlo.ranges.\"" + key + "\"";
      const toml::table* r = node.as_table();
      if (!r) throw scenario::ScenarioError(where + ": must be { distribution = ..., relative = ... | absolute = ... }");
      Distribution d = Distribution::Uniform;
      std::optional<double> rel, abs;
      const toml::node* center = nullptr;
      for (const auto& [rk, rn] : *r) {
        const std::string f(rk.str());
        if (f == "distribution") {
          const auto v = rn.value<std::string>();
          if (v == "uniform") d = Distribution::Uniform;
          else if (v == "normal") d = Distribution::Normal;
          else throw scenario::ScenarioError(where + ".distribution: must be \"uniform\" or \"normal\"");
        } else if (f == "relative") {
          rel = rn.value<double>();
          if (!rel) throw scenario::ScenarioError(where + ".relative: must be a number");
        } else if (f == "absolute") {
          abs = abs.has_value() ? abs : rn.value<double>();
          if (!abs) throw scenario::ScenarioError(where + ".absolute: must be a number");
        } else if (f == "center") {
          center = &rn;
        } else {
          throw scenario::ScenarioError(where + "." + f + ": unknown setting (distribution, relative, absolute, center)");
        }
      }
      if (rel.has_value() == abs.has_value()) throw scenario::ScenarioError(where + ": give exactly one of relative, absolute");
      (void)scenario_number(s, key);  // a numeric scenario key, or an error naming it
      box.ranges.push_back(make_range(s, key, d, rel.has_value(), rel ? *rel : *abs, center, where));
      listed.push_back(key);
    }
  }
  if (default_rel > 0.0) {
    std::vector<McRange> defaults;
    for (const auto& key : default_keys()) {
      if (std::find(listed.begin(), listed.end(), key) != listed.end()) continue;
      defaults.push_back(make_range(s, key, Distribution::Uniform, true, default_rel, nullptr, "montecarlo"));
    }
    box.ranges.insert(box.ranges.begin(), defaults.begin(), defaults.end());
  }
  return box;
}

McBox load_montecarlo_box(const std::string& path, const scenario::Scenario& s) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw scenario::ScenarioError(fmt::format("{}: cannot open scenario file", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_montecarlo_box(ss.str(), path, s);
}

std::vector<double> draw_values(const McBox& box, std::uint64_t seed, std::uint64_t i) {
  std::mt19937_64 g(sim::stream_seed(seed, i));
  std::vector<double> v;
  v.reserve(box.ranges.size());
  for (const auto& r : box.ranges) {
    // Two uniforms per key whatever the distribution, so adding a key never shifts another's draw
    // pattern within a key and the stream position depends only on the key's place.
    const double u1 = uniform01(g), u2 = uniform01(g);
    if (r.distribution == Distribution::Uniform) {
      v.push_back(r.center + r.width * (2.0 * u1 - 1.0));
    } else {
      const double n = std::sqrt(-2.0 * std::log1p(-u1)) * std::cos(2.0 * 3.14159265358979323846 * u2);
      v.push_back(r.center + r.width * n);
    }
  }
  return v;
}

std::vector<scenario::Override> as_overrides(const McBox& box, const std::vector<double>& values) {
  std::vector<scenario::Override> o;
  for (std::size_t j = 0; j < box.ranges.size(); ++j) o.push_back({box.ranges[j].key, exact(values[j])});
  return o;
}

std::string replay_line(const std::string& file, const std::vector<scenario::Override>& overrides, const std::string& out_dir) {
  std::string line = "ehs run " + shell_quote(file);
  for (const auto& o : overrides) line += " --set " + shell_quote(o.key + "=" + o.value);
  return line + " --out " + shell_quote(out_dir);
}

analysis::SampledCheckReport check_scenario(const scenario::Scenario& s, const analysis::SampledCheckOptions& o) {
  if (s.sim.mode != scenario::SimMode::Sampled) throw scenario::ScenarioError(s.name + ": check needs sim.mode = \"sampled\"");
  if (s.controller.type != "proposed") {
    throw scenario::ScenarioError(s.name + ": check analyses controller.type = \"proposed\" (HGESO + (55)), not \"" +
                        s.controller.type + "\"");
  }
  if (o.window < 1 || o.window > kMaxCheckWindow) {
    throw scenario::ScenarioError(fmt::format("{}: window (--window) = {}: must be a whole number of samples in [1, {}]", s.name,
                                    o.window, kMaxCheckWindow));
  }
  analysis::SampledCheckOptions budgeted = o;  // the scenario's wall-time budget bounds the check too
  budgeted.max_wall_time_s = std::min(o.max_wall_time_s, s.sim.run.max_wall_time_s);
  try {
    return analysis::check_sampled_loop(scenario::proposed_controller_params(s), scenario::sampled_spec(s), budgeted);
  } catch (const std::invalid_argument& e) {
    throw scenario::ScenarioError(s.name + ": " + e.what());
  }
}

// The check `ehs run` makes: along the reference (no second simulation), over at most the first
// kQuickCheckHorizon_s of it, so that its cost and memory do not grow with the run's duration.
constexpr double kQuickCheckHorizon_s = 10.0;
analysis::SampledCheckReport quick_check(const scenario::Scenario& s, const sim::RunResult&) {
  analysis::SampledCheckOptions o;
  o.margins = false;
  o.window = 1;  // along the reference the frozen-time radius and the windowed one agree (docs/design-tools.md)
  o.simulate = false;
  scenario::Scenario horizon = s;
  horizon.sim.run.duration_s = std::min(s.sim.run.duration_s, kQuickCheckHorizon_s);
  return analysis::check_sampled_loop(scenario::proposed_controller_params(horizon), scenario::sampled_spec(horizon), o);
}

namespace {
using J = nlohmann::ordered_json;  // a non-finite number is written as null (nlohmann-json's rule)
J report_json(const analysis::SampledCheckReport& r) {
  return {{"verdict", analysis::verdict_name(r.verdict)},
          {"max_spectral_radius", r.max_spectral_radius},
          {"time_of_max_s", r.time_of_max_s},
          {"median_spectral_radius", r.median_spectral_radius},
          {"delay_margin_s", r.delay_margin_s},
          {"gain_margin_low", r.gain_margin_low},
          {"gain_margin_high", r.gain_margin_high},
          {"max_current_mA", r.max_current_mA},
          {"rated_current_mA", r.rated_current_mA},
          {"saturated_samples", r.saturated_samples},
          {"kd_bound_rad_s", r.kd_bound_rad_s},
          {"sample_time_s", r.sample_time_s},
          {"trajectory_completed", r.trajectory_completed},
          {"steady_peak_error_m", r.steady_peak_error_m},
          {"reasons", r.reasons},
          {"broken_rules", r.broken_rules},
          {"radius_times_s", r.times_s},
          {"radius", r.radii}};
}
}  // namespace

std::string check_json(const scenario::Scenario& s, const analysis::SampledCheckReport& r, const WorstCase* worst) {
  J out = {{"scenario", s.name}, {"check", report_json(r)}};
  if (worst) {
    out["worst_case"] = {{"combination", worst->worst_label},
                         {"replay", worst->replay},
                         {"points_evaluated", worst->points_evaluated},
                         {"report", report_json(worst->worst)}};
  }
  return results::json_text(out);
}

std::string run_check_verdict(const scenario::Scenario& s, const sim::RunResult& run, std::string& warning) {
  warning.clear();
  if (s.sim.mode != scenario::SimMode::Sampled || s.controller.type != "proposed") return {};
  const analysis::SampledCheckReport r = quick_check(s, run);
  if (r.verdict != analysis::CheckVerdict::Stable) {
    warning = fmt::format("the pre-flight check finds this design {} ({}); see `ehs check`",
                          analysis::verdict_name(r.verdict), r.reasons.empty() ? std::string() : r.reasons.front());
  }
  return analysis::verdict_name(r.verdict);
}

}  // namespace ehs::studies

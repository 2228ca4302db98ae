// SPDX-License-Identifier: BSD-3-Clause
// `ehs check --worst-case`: the search of the [montecarlo] box for its worst point
// (studies/design.hpp, docs/design-tools.md).
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>

#include "ehs/sim/sensors.hpp"
#include "ehs/studies/design.hpp"

namespace ehs::studies {

namespace {

double end_of(const McRange& r, int sign) {
  return r.center + sign * (r.distribution == Distribution::Normal ? 2.0 : 1.0) * r.width;
}

/// The search of `ehs check --worst-case`, under the scenario's wall-time budget (sim.max_wall_time_s).
class WorstCaseSearch {
 public:
  WorstCaseSearch(const std::string& path, const std::vector<scenario::Override>& overrides)
      : path_(path), overrides_(overrides), t_start_(std::chrono::steady_clock::now()) {
    const scenario::Scenario base = scenario::load_scenario(path, overrides);
    box_ = load_montecarlo_box(path, base);
    budget_s_ = base.sim.run.max_wall_time_s;
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    text_ = ss.str();
    for (const auto& r : box_.ranges) center_.push_back(r.center);
    quick_.margins = false;
    quick_.points = 100;
    quick_.window = 1;
    quick_.simulate = false;  // the radius along the reference needs no simulation
  }

  /// The seconds left of the budget; throws CheckBudgetSpent (naming the search) when spent.
  double remaining_s(bool spent = false) const {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start_).count();
    if (spent || el > budget_s_) {
      throw analysis::CheckBudgetSpent(fmt::format(
          "check --worst-case: wall-time budget spent after {:.3g} s and {} points (sim.max_wall_time_s = {} s)", el,
          w_.points_evaluated, budget_s_));
    }
    return budget_s_ - el;
  }

  /// The radius of the quick check at `values` (inf if the trajectory did not complete; -1 for a
  /// combination the rules refuse, which is not a design point).
  double evaluate(const std::vector<double>& values) {
    std::vector<scenario::Override> o = overrides_;
    const std::vector<scenario::Override> d = as_overrides(box_, values);
    o.insert(o.end(), d.begin(), d.end());
    ++w_.points_evaluated;
    double sc = std::numeric_limits<double>::infinity();
    try {
      analysis::SampledCheckOptions q = quick_;
      q.max_wall_time_s = remaining_s();
      const analysis::SampledCheckReport r = check_scenario(scenario::parse_scenario(text_, path_, o), q);
      if (r.trajectory_completed) sc = r.max_spectral_radius;
    } catch (const analysis::CheckBudgetSpent&) {
      remaining_s(true);  // the search's budget, named as such
    } catch (const scenario::ScenarioError&) {
      return -1.0;
    }
    if (sc > worst_score_) {
      worst_score_ = sc;
      worst_o_ = d;
    }
    return sc;
  }

  /// One key at a time to each end, then every vertex of the five most influential keys.
  void vertices() {
    std::vector<std::pair<double, std::size_t>> influence;
    for (std::size_t j = 0; j < box_.ranges.size(); ++j) {
      if (box_.ranges[j].width == 0.0) continue;
      double m = 0.0;
      for (int sign : {-1, 1}) {
        std::vector<double> v = center_;
        v[j] = end_of(box_.ranges[j], sign);
        m = std::max(m, evaluate(v));
      }
      influence.emplace_back(m, j);
    }
    std::sort(influence.begin(), influence.end(), [](auto a, auto b) { return a.first > b.first; });
    const std::size_t nv = std::min<std::size_t>(5, influence.size());
    for (std::size_t i = 0; i < nv; ++i) w_.vertex_keys.push_back(box_.ranges[influence[i].second].key);
    for (std::size_t mask = 0; mask < (std::size_t{1} << nv); ++mask) {
      std::vector<double> v = center_;
      for (std::size_t i = 0; i < nv; ++i) {
        const std::size_t j = influence[i].second;
        v[j] = end_of(box_.ranges[j], (mask >> i) & 1 ? 1 : -1);
      }
      evaluate(v);
      ++w_.vertices;
    }
  }

  /// Uniform points over the box (ends as in vertices()), from `seed`.
  void random_points(std::size_t count, std::uint64_t seed) {
    std::mt19937_64 g(sim::stream_seed(seed, 0x5eed));
    for (std::size_t i = 0; i < count; ++i) {
      std::vector<double> v = center_;
      for (std::size_t j = 0; j < box_.ranges.size(); ++j) {
        const double u = static_cast<double>(g() >> 11) * 0x1.0p-53;
        v[j] = end_of(box_.ranges[j], -1) + (end_of(box_.ranges[j], 1) - end_of(box_.ranges[j], -1)) * u;
      }
      evaluate(v);
      ++w_.random_points;
    }
  }

  /// The full check at the worst point found, its label and its replay line.
  WorstCase finish() {
    std::vector<scenario::Override> o = overrides_;
    o.insert(o.end(), worst_o_.begin(), worst_o_.end());
    analysis::SampledCheckOptions full;
    full.max_wall_time_s = remaining_s();
    try {
      w_.worst = check_scenario(scenario::parse_scenario(text_, path_, o), full);
    } catch (const analysis::CheckBudgetSpent&) {
      remaining_s(true);
    }
    w_.worst_overrides = worst_o_;
    std::vector<std::string> parts;
    for (std::size_t j = 0; j < worst_o_.size(); ++j) {
      if (std::stod(worst_o_[j].value) != box_.ranges[j].center) parts.push_back(worst_o_[j].key + "=" + worst_o_[j].value);
    }
    w_.worst_label = parts.empty() ? "the center of the box" : fmt::format("{}", fmt::join(parts, ", "));
    std::string line = "ehs check " + shell_quote(path_);
    for (const auto& x : o) line += " --set " + shell_quote(x.key + "=" + x.value);
    w_.replay = line;
    return w_;
  }

 private:
  std::string path_, text_;
  std::vector<scenario::Override> overrides_;
  McBox box_;
  double budget_s_ = 0.0;
  std::chrono::steady_clock::time_point t_start_;
  std::vector<double> center_;
  analysis::SampledCheckOptions quick_;
  WorstCase w_;
  double worst_score_ = -1.0;
  std::vector<scenario::Override> worst_o_;
};

}  // namespace

WorstCase worst_case_check(const std::string& path, const std::vector<scenario::Override>& overrides, std::size_t random_points,
                           std::uint64_t seed) {
  if (random_points > kMaxRandomPoints) {
    throw scenario::ScenarioError(fmt::format("random points (--random-points) = {}: must be in [0, {}]", random_points,
                                    kMaxRandomPoints));
  }
  WorstCaseSearch search(path, overrides);
  search.vertices();
  search.random_points(random_points, seed);
  return search.finish();
}

}  // namespace ehs::studies

// SPDX-License-Identifier: BSD-3-Clause
// Step 2 of the fit (ehs/identify/fit.hpp; docs/identification.md): the output error over
// multiple-shooting segments from every candidate start, then the covariance and the report
// (fit_report.cpp) and the held-out validation (validation.cpp). The residuals: output_error.hpp;
// the equation error's start: equation_error.cpp.
#include "ehs/identify/fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>
#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "output_error_fit.hpp"
#include "validation.hpp"

namespace ehs::identify {

namespace detail {

// The number of held-out rows: the last validation_fraction of the log, at least segment_s long.
std::size_t held_out_rows(const AxisLog& full, const FitOptions& o) {
  const std::size_t n_val =
      static_cast<std::size_t>(std::llround(o.validation_fraction * static_cast<double>(full.size())));
  const std::size_t n_fit = full.size() - n_val;
  if (n_val > 0) {
    const double held = full.t_s.back() - full.t_s[n_fit];
    if (!(held >= o.segment_s - 0.5 * mean_dt(full))) {
      throw IdentifyError(fmt::format(
          "identify.validation_fraction: must leave a held-out part at least identify.segment_s = {:.4g} s long "
          "(got {:.4g} of the log's {:.4g} s: {:.4g} s)",
          o.segment_s, o.validation_fraction, full.t_s.back() - full.t_s.front(), held));
    }
  }
  return n_val;
}

// The first n_fit rows of the log.
AxisLog head_of(const AxisLog& full, std::size_t n_fit) {
  auto head = [&](const std::vector<double>& v) {
    return v.empty() ? v : std::vector<double>(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(n_fit));
  };
  AxisLog part;
  part.t_s = head(full.t_s);
  part.current_mA = head(full.current_mA);
  part.position_m = head(full.position_m);
  part.load_pressure_Pa = head(full.load_pressure_Pa);
  part.pressure_A_Pa = head(full.pressure_A_Pa);
  part.pressure_B_Pa = head(full.pressure_B_Pa);
  part.current_rate_mA_per_s = head(full.current_rate_mA_per_s);
  return part;
}

// The fitted part must be long enough and excited: the current (the only input) and the position
// must change.
void check_excited(const AxisLog& log, std::size_t n_val, const FitOptions& o) {
  const double duration = log.t_s.back() - log.t_s.front();
  const double need = 2.0 * o.segment_s;
  if (log.size() < 50 || duration < need) {
    throw IdentifyError(
        fmt::format("identify: the log is too short to identify the groups: {} rows over {:.4g} s{}; at "
                    "least 50 rows and 2 segments of identify.segment_s = {:.4g} s are needed",
                    log.size(), duration,
                    n_val > 0 ? fmt::format(" (the fitted part, before the {} held-out rows)", n_val) : "",
                    o.segment_s));
  }
  const auto [umin, umax] = std::minmax_element(log.current_mA.begin(), log.current_mA.end());
  if (*umax - *umin <= 0.0) {
    throw IdentifyError(
        fmt::format("identify: group b_u (valve gain) and every other group are not excited: the column "
                    "current_mA is constant ({} mA) over the whole log",
                    *umin));
  }
  const auto [xmin, xmax] = std::minmax_element(log.position_m.begin(), log.position_m.end());
  if (*xmax - *xmin <= 0.0) {
    throw IdentifyError(
        "identify: group a1 (k/m) and the mechanical groups are not excited: the column position_m is "
        "constant over the whole log (the piston did not move)");
  }
}

}  // namespace detail

namespace {

using namespace detail;

// The candidate starts of the output error and their names (FitResult::start_source): the nominal
// groups, and with the equation error its groups and its force balance's with the nominal hydraulics.
void candidate_starts(const AxisLog& log, const Model6::Known& known, const std::array<double, Model6::kGroups>& nominal,
                      const FitOptions& o, std::vector<std::array<double, Model6::kGroups>>& starts,
                      std::vector<std::string>& names) {
  std::array<double, Model6::kGroups> start = nominal;
  std::string why;
  const bool ee =
      o.equation_error_start && equation_error_start(log, known, nominal, o.savgol_half_width, start, why);
  starts = {nominal};
  names = {ee ? "nominal (the equation error's start fitted the log less well)"
              : (o.equation_error_start ? "nominal (" + why + ")" : "nominal")};
  if (ee) {
    starts.push_back(start);
    names.push_back(why.empty() ? "equation error" : "equation error (" + why + ")");
    // The force balance's groups with the nominal hydraulic ones.
    std::array<double, Model6::kGroups> mixed = nominal;
    for (auto k : {Model6::A1, Model6::A2, Model6::A3, Model6::FL}) mixed[k] = start[k];
    starts.push_back(mixed);
    names.push_back("equation error for a1, a2, a3, F_L; nominal h2, h3, b_u");
  }
}

}  // namespace

FitResult fit_model6(const AxisLog& full, const Model6::Known& known,
                     const std::array<double, Model6::kGroups>& nominal, const FitOptions& o) {
  if (auto e = o.validate(); !e.empty()) throw IdentifyError(e);
  if (full.size() < 2) {
    throw IdentifyError(fmt::format("identify: the log is too short to identify the groups: {} rows", full.size()));
  }
  // The held-out part: the last validation_fraction of the rows, never seen by the fit.
  const std::size_t n_val = held_out_rows(full, o);
  const std::size_t n_fit = full.size() - n_val;
  AxisLog fit_part;
  if (n_val > 0) fit_part = head_of(full, n_fit);
  const AxisLog& log = n_val > 0 ? fit_part : full;
  // Ceres reports a rank-deficient covariance as a glog warning; the fit names the group itself.
  // Only when the host has not set glog up (then its settings are its own).
  if (!google::IsGoogleLoggingInitialized()) FLAGS_minloglevel = google::GLOG_ERROR;
  check_excited(log, n_val, o);
  std::vector<std::array<double, Model6::kGroups>> starts;
  std::vector<std::string> names;
  candidate_starts(log, known, nominal, o, starts, names);
  std::size_t chosen = 0;
  FitResult r = OutputErrorFit<Model6>(log, known, o).run(starts, chosen);
  r.start_source = names[chosen];
  r.fit_rows = n_fit;
  if (n_val > 0) {
    std::array<double, Model6::kGroups> g{};
    for (std::size_t k = 0; k < Model6::kGroups; ++k) g[k] = r.groups[k].value;
    r.validation = validate_fit<Model6>(full, n_fit, known, g, nominal, o);
  }
  return r;
}

}  // namespace ehs::identify

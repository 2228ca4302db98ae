// SPDX-License-Identifier: BSD-3-Clause
// Step 3 of the fit (ehs/identify/fit.hpp; docs/identification.md), private to src/identify: the
// covariance of the groups from Ceres with the segment states marginalised, the group that a
// singular information points at, and the groups' estimates, standard errors and 95 % intervals.
#pragma once

#include <ceres/ceres.h>

#include <cstddef>
#include <vector>

#include "ehs/identify/fit.hpp"

namespace ehs::identify::detail {

/// The fit's groups as report_groups needs them: their description, start, value, the scale of
/// the non-log ones, which are given (not fitted), and the smallest load a load's standard error
/// is judged against: 0.01 A_p P_s.
struct GroupsAtEstimate {
  const GroupInfo* info = nullptr;
  std::size_t count = 0;
  const double* start = nullptr;
  const double* value = nullptr;
  const double* scale = nullptr;
  const std::vector<int>* fixed = nullptr;
  double load_floor_N = 0.0;
};

/// The covariance (count x count, row-major) of the group parameters q of `problem`, unscaled.
/// A singular information throws IdentifyError naming the group its weakest direction points at.
std::vector<double> group_covariance(ceres::Problem& problem, double* q, const GroupsAtEstimate& g);

/// res.covariance (C times res.variance_factor), res.correlation and res.groups from the estimate;
/// throws IdentifyError naming every fitted group with a relative standard error above
/// max_relative_std_error and what would excite it.
void report_groups(FitResult& res, const std::vector<double>& C, const GroupsAtEstimate& g,
                   double max_relative_std_error);

}  // namespace ehs::identify::detail

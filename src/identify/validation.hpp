// SPDX-License-Identifier: BSD-3-Clause
// The validation of a fit on the held-out part of its log (FitOptions::validation_fraction,
// ehs/identify/fit.hpp; docs/identification.md), private to src/identify.
#pragma once

#include <array>
#include <cstddef>

#include "ehs/identify/fit.hpp"

namespace ehs::identify::detail {

/// The held-out rows [first, n) of the log, in windows of o.segment_s, each run free from the
/// state read off the smoothed held-out rows, with the groups g and with the nominal groups.
Validation validate_model6(const AxisLog& log, std::size_t first, const Model6::Known& known,
                           const std::array<double, Model6::kGroups>& g,
                           const std::array<double, Model6::kGroups>& nominal, const FitOptions& o);

}  // namespace ehs::identify::detail

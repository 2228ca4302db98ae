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
/// M: Model6 or ModelTwoChamber (instantiated in validation.cpp).
template <class M>
Validation validate_fit(const AxisLog& log, std::size_t first, const typename M::Known& known,
                        const std::array<double, M::kGroups>& g, const std::array<double, M::kGroups>& nominal,
                        const FitOptions& o);

/// The number of held-out rows (the last validation_fraction of the log, at least segment_s long;
/// else IdentifyError), the first n_fit rows of a log, and the refusal of a fitted part that is too
/// short or not excited (fit.cpp).
std::size_t held_out_rows(const AxisLog& full, const FitOptions& o);
AxisLog head_of(const AxisLog& full, std::size_t n_fit);
void check_excited(const AxisLog& log, std::size_t n_val, const FitOptions& o);

}  // namespace ehs::identify::detail

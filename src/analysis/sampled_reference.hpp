// SPDX-License-Identifier: BSD-3-Clause
// Internal to ehs::analysis: the reference trajectory the linearised sampled loop of `ehs check`
// follows along the reference (sampled_linearisation.cpp).
#pragma once

#include "ehs/model/normal_form.hpp"
#include "ehs/rt/reference.hpp"
#include "ehs/sim/recorder.hpp"
#include "ehs/sim/true_plant.hpp"

namespace ehs::analysis::detail {

/// The reference trajectory: the true plant following x1d exactly. From (5),
/// A_p x3 = m r'' + k r + b r' + F_L + F_F(r'), and from (6) the current that gives that x3'.
sim::TraceRow reference_row(const sim::TruePlant& plant, const model::PlantParams& tp, const sim::FrictionParams& f,
                            const sim::LoadParams& l, const rt::Reference& ref, const model::Coefficients& nominal,
                            double t, double t_u);

}  // namespace ehs::analysis::detail

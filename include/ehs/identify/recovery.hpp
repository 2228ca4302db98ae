// SPDX-License-Identifier: BSD-3-Clause
// The recovery study of the identification (docs/identification.md, `ehs recovery`): for each of
// N seeded draws, a true plant drawn uniformly within +-relative of the scenario's nominal (every
// plant parameter except the given A_p and P_s; the scenario's friction and load), the excitation
// experiment on the simulator (the scenario's 12-bit position ADC, added position and pressure
// noise), and the identification of its log; per group the relative error of the estimate and
// whether the reported 95 % interval holds the truth.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ehs/identify/excitation.hpp"
#include "ehs/identify/fit.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::identify {

struct RecoveryOptions {
  std::size_t draws = 20;
  std::uint64_t seed = 1;
  double relative = 0.2;           ///< half-width of the uniform draw of each plant parameter
  double position_noise_m = 2e-6;  ///< added before the position ADC
  double pressure_noise_Pa = 2e4;  ///< load-pressure sensor noise
  ExcitationSettings excitation;   ///< the scenario file's [excitation] (or defaults)
  FitOptions fit;
};

struct RecoveryDraw {
  std::size_t index = 0;
  std::vector<double> truth, estimate, ci_lo, ci_hi;  ///< per group (RecoveryStudy::group_names)
  double fit_time_s = 0.0;
  double max_abs_position_m = 0.0;  ///< the true piston's largest excursion in the experiment
  std::string error;  ///< non-empty: the identification refused or failed
};

struct GroupSummary {
  std::string name;
  double median_abs_rel_error = 0.0, worst_abs_rel_error = 0.0;
  std::size_t covered = 0, counted = 0;
};

struct RecoveryStudy {
  RecoveryOptions options;
  /// The fitted model's groups: Model6's, or ModelTwoChamber's for a scenario whose
  /// true_plant.model is two_chamber (then the log has p_A, p_B, the fit is identify.model =
  /// two_chamber and a datasheet valve's rated flow is drawn too).
  std::vector<std::string> group_names;
  std::vector<RecoveryDraw> draws;
  std::vector<GroupSummary> groups;
  double median_fit_time_s = 0.0;
  double max_abs_position_m = 0.0;  ///< over every draw's experiment
  double half_stroke_m = 0.0;       ///< half the axis stroke (the excitation tests keep below it)
};

/// The targets of the study (docs/identification.md): per group, median and worst relative error,
/// and the share of draws whose 95 % interval holds the truth (17 of 20).
inline constexpr double kRecoveryMedianTarget = 0.02;
inline constexpr double kRecoveryWorstTarget = 0.05;
inline constexpr double kRecoveryCoverageTarget = 0.85;
/// "met", or "not met: " and which target and by how much (a refused draw misses the target).
[[nodiscard]] std::string recovery_verdict(const GroupSummary& g, std::size_t draws);

/// Runs the study on the scenario (sensors and axis from it). Throws scenario::ScenarioError on bad settings.
[[nodiscard]] RecoveryStudy run_recovery_study(const scenario::Scenario& s, const RecoveryOptions& o);
/// The per-group table (markdown) and the per-draw rows (CSV).
[[nodiscard]] std::string recovery_markdown(const RecoveryStudy& r);
[[nodiscard]] std::string recovery_csv(const RecoveryStudy& r);

}  // namespace ehs::identify

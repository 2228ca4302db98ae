// SPDX-License-Identifier: BSD-3-Clause
// Identification of a scenario's axis from a log (docs/identification.md): the log file, the
// fit of model (6) (fit.hpp) with A_p, P_s and friction from the scenario, and the results
// directory of `ehs identify`: identified.toml (the scenario with the estimated plant and a
// [montecarlo] box of +-N sigma), fit.json and fit.csv (measured vs simulated, for fit.png).
#pragma once

#include <string>
#include <vector>

#include "ehs/identify/fit.hpp"
#include "ehs/results/output.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::identify {

/// Reads a log CSV (one header row). Throws IdentifyError naming the file, line and column:
/// missing file or column, a value that is not a finite number, a time that does not increase.
[[nodiscard]] AxisLog read_axis_log(const std::string& path);
/// The same from text (`origin` names it).
[[nodiscard]] AxisLog parse_axis_log(const std::string& text, const std::string& origin);
/// The log as CSV (the columns above; pressure only if logged), 10 significant digits+.
[[nodiscard]] std::string axis_log_csv(const AxisLog& log);

/// What the fit takes from the scenario: A_p, P_s (nominal plant) and the friction curve.
[[nodiscard]] Model6::Known known_of(const scenario::Scenario& s);
/// The nominal groups of the scenario (its plant.*, load.value_N), the fit's fallback start.
[[nodiscard]] std::array<double, Model6::kGroups> nominal_groups(const scenario::Scenario& s);

struct Identification {
  scenario::Scenario scenario;    ///< as given
  scenario::Scenario identified;  ///< plant = the estimate, no uncertainty, constant load = the estimate
  FitResult fit;
  FitOptions fit_options;
  std::string log_origin;
};

/// Fits the log to the scenario's axis. Throws IdentifyError (bad log, unidentifiable group).
[[nodiscard]] Identification identify_axis(const AxisLog& log, const scenario::Scenario& s, const FitOptions& o,
                                           const std::string& log_origin);

/// The [montecarlo] table of +-sigmas standard errors (uniform) on the plant parameters the
/// groups determine (uncertainty.m, k, b, beta_e, Cil, Cel, kv) and load.value_N.
[[nodiscard]] std::string montecarlo_box_toml(const Identification& id, double sigmas);
/// identified.toml: the identified scenario with that box.
[[nodiscard]] std::string identified_toml(const Identification& id, double sigmas);
/// fit.json: estimates, standard errors, 95 % intervals, correlation, residual statistics.
[[nodiscard]] std::string fit_json(const Identification& id, double sigmas);
/// fit.csv: time, measured and simulated position and pressure (the model over each segment from
/// the fit's segment start state; on the held-out rows, validation = 1, the validation's free runs).
[[nodiscard]] std::string fit_csv(const Identification& id, const AxisLog& log);
/// The files of `ehs identify --out DIR`.
/// Markdown table of the fit's settings (ehs identify's options, ehs.identify's names; docs/identification.md
/// has it, a test compares).
[[nodiscard]] std::string fit_options_markdown();
/// The terminal's summary of the validation (empty if no part was held out): rows, windows, the
/// position error's RMS and maximum in um, beside the nominal model's.
[[nodiscard]] std::string validation_summary(const Identification& id);
[[nodiscard]] std::vector<results::OutputFile> identification_files(const Identification& id, const AxisLog& log,
                                                               double sigmas);

}  // namespace ehs::identify

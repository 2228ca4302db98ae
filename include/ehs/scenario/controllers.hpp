// SPDX-License-Identifier: BSD-3-Clause
// The registry of sampled controllers: one row per controller.type. Everything that lists
// controllers reads it: the values of controller.type, make_controller(), the validation of a
// scenario (every controller's settings are checked whichever one runs, so that a file that
// `ehs compare` runs with all of them does not fail on the third), `ehs compare`'s default list
// and the key reference. Adding a controller: its rt files, and one row in
// ehs/config/controller_rows.hpp (these rows are made from it).
#pragma once

#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ehs/scenario/schema.hpp"
#include "ehs/rt/axis_controller.hpp"

namespace ehs::scenario {

struct ControllerRow {
  std::string_view name;      ///< the controller.type value
  std::string_view label;     ///< its name in figures and captions (metrics.json's controller_label)
  std::string_view doc;       ///< one line for `ehs keys` and the docs
  std::string_view sections;  ///< the scenario sections its parameters come from
  /// Builds the controller of a scenario; throws ScenarioError if its parameters are refused.
  std::unique_ptr<rt::AxisController> (*make)(const Scenario&);
  /// The rules of its assembled parameters that the per-key rules do not cover; empty if valid.
  std::string (*check)(const Scenario&);
  bool continuous = false;        ///< also runs in sim.mode = "continuous"
  bool default_compared = false;  ///< in `ehs compare`'s default list
  /// Rules that hold only when this controller runs (e.g. a sensor it needs); may be null.
  std::string (*check_selected)(const Scenario&) = nullptr;
};

/// Every row, in registry order.
[[nodiscard]] std::span<const ControllerRow> controllers() noexcept;
/// The row of a name; throws ScenarioError naming the valid names if there is none.
[[nodiscard]] const ControllerRow& controller(std::string_view name);

/// Parses "proposed,backstepping,pid" (registry names, no duplicates, at least one). Throws ScenarioError.
[[nodiscard]] std::vector<std::string> parse_controller_list(const std::string& list);
/// `ehs compare`'s default list: the rows marked default_compared.
[[nodiscard]] std::string default_comparison();

/// True for the three forms of the baseline (72).
[[nodiscard]] bool is_backstepping(std::string_view type) noexcept;

/// The sampled controller of a scenario (controller.type). Throws ScenarioError on bad settings.
[[nodiscard]] std::unique_ptr<rt::AxisController> make_controller(const Scenario& s);

}  // namespace ehs::scenario

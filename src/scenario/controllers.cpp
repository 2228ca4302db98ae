// SPDX-License-Identifier: BSD-3-Clause
// The registry of sampled controllers (controllers.hpp): one row per row type of
// config/controller_rows.hpp, in its order.
#include "ehs/scenario/controllers.hpp"

#include <fmt/format.h>

#include <array>
#include <sstream>
#include <stdexcept>

#include "ehs/config/controller_rows.hpp"
#include "ehs/scenario/scenario.hpp"

namespace ehs::scenario {
namespace {

// A row of config/controller_rows.hpp as the registry's runtime row: its factory and checks.
template <class R>
std::unique_ptr<rt::AxisController> make(const Scenario& s) {
  try {
    return std::make_unique<typename R::Controller>(R::params(s));
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(fmt::format("controller.type = \"{}\": {}", s.controller.type, e.what()));
  }
}
template <class R>
std::string check(const Scenario& s) {
  return R::params(s).validate();
}
template <class R>
constexpr ControllerRow row() {
  ControllerRow r{R::name, R::label, R::doc, R::sections, make<R>, check<R>, R::continuous, R::default_compared};
  if constexpr (requires(const Scenario& s) { R::check_selected(s); })
    r.check_selected = R::template check_selected<Scenario>;
  return r;
}
template <class... R>
constexpr auto rows_of(config::rows::List<R...>) {
  return std::array{row<R>()...};
}

constexpr auto kRows = rows_of(config::rows::Registry{});

constexpr auto kNames = [] {
  std::array<std::string_view, kRows.size()> n{};
  for (std::size_t i = 0; i < kRows.size(); ++i) n[i] = kRows[i].name;
  return n;
}();

}  // namespace

std::span<const std::string_view> controller_names() noexcept { return kNames; }
std::span<const ControllerRow> controllers() noexcept { return kRows; }

const ControllerRow& controller(std::string_view name) {
  for (const auto& r : kRows) {
    if (r.name == name) return r;
  }
  throw ScenarioError(fmt::format("unknown controller '{}': must be {}", name, param::Names{kNames}.text()));
}

bool is_backstepping(std::string_view type) noexcept { return type.rfind("backstepping", 0) == 0; }

std::vector<std::string> parse_controller_list(const std::string& list) {
  std::vector<std::string> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const auto b = item.find_first_not_of(" \t");
    const auto e = item.find_last_not_of(" \t");
    if (b == std::string::npos) throw ScenarioError("controllers: empty name in '" + list + "'");
    const std::string name(controller(item.substr(b, e - b + 1)).name);
    for (const auto& u : out) {
      if (u == name) throw ScenarioError(fmt::format("controllers: '{}' is listed twice", name));
    }
    out.push_back(name);
  }
  if (out.empty()) throw ScenarioError("controllers: name at least one controller");
  return out;
}

std::string default_comparison() {
  std::string s;
  for (const auto& r : kRows) {
    if (r.default_compared) s += (s.empty() ? "" : ",") + std::string(r.name);
  }
  return s;
}

std::unique_ptr<rt::AxisController> make_controller(const Scenario& s) {
  if (auto e = s.validate(); !e.empty()) throw ScenarioError(s.name + ": " + e);
  return controller(s.controller.type).make(s);
}

}  // namespace ehs::scenario

// SPDX-License-Identifier: BSD-3-Clause
// The controllers of a configuration (controller_config.hpp): the rows of the registry
// (controller_rows.hpp) that have a C ABI struct, their parameters, validation and creation.
#include <memory>
#include <stdexcept>
#include <string>

#include "ehs/config/controller_config.hpp"
#include "ehs/config/controller_rows.hpp"
#include "ehs/model/describe_walk.hpp"

namespace ehs::config {
namespace {

// f(Row{}) for the row named `type` that this library creates; false if there is none.
template <class F, class... R>
bool with_row(std::string_view type, F&& f, rows::List<R...>) {
  bool found = false;
  (
      [&] {
        if constexpr (rows::kHasCStruct<R>) {
          if (!found && type == R::name) {
            found = true;
            f(R{});
          }
        }
      }(),
      ...);
  return found;
}

[[noreturn]] void refuse_type(std::string_view type) {
  throw ConfigError("controller.type: \"" + std::string(type) + "\" is not allowed; " +
                    param::Names{kControllerTypes}.text());
}

}  // namespace

ControllerParams params_of(const ControllerConfig& c, std::string_view type) {
  ControllerParams p;
  if (!with_row(
          type, [&](auto row) { p = decltype(row)::params(c); }, rows::Registry{}))
    refuse_type(type);
  return p;
}

ControllerParams controller_params(const ControllerConfig& c) { return params_of(c, c.controller.type); }

std::string validate(const ControllerConfig& c) {
  param::SectionValidator v;
  param::describe(c, v);
  if (!v.error.empty()) return v.error;
  // A scenario is a configuration whose controller.type may name any registry row; this library
  // creates only kControllerTypes (the reader of a text refuses the others by the same message).
  if (const param::Names created{kControllerTypes}; !created.contains(c.controller.type)) {
    return "controller.type: " + param::not_allowed(c.controller.type, created);
  }
  if (c.observer.use_gains) {
    return "observer.l1..l4/epsilon: these are the continuous HGESO (38) gains; in sim.mode = \"sampled\" "
           "the "
           "discrete observer is designed from observer.bandwidth_rad_s";
  }
  for (const std::string_view type : kControllerTypes) {
    if (auto e = std::visit([](const auto& x) { return x.validate(); }, params_of(c, type)); !e.empty()) {
      return "controller.type = \"" + std::string(type) + "\": " + e;
    }
  }
  return {};
}

std::unique_ptr<rt::AxisController> make_controller(const ControllerConfig& c) {
  if (auto e = validate(c); !e.empty()) throw ConfigError(e);
  std::unique_ptr<rt::AxisController> out;
  try {
    const bool found = with_row(
        c.controller.type,
        [&](auto row) {
          using R = decltype(row);
          out = std::make_unique<typename R::Controller>(R::params(c));
        },
        rows::Registry{});
    if (!found) refuse_type(c.controller.type);
  } catch (const std::invalid_argument& e) {
    throw ConfigError("controller.type = \"" + c.controller.type + "\": " + e.what());
  }
  return out;
}

}  // namespace ehs::config

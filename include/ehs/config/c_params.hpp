// SPDX-License-Identifier: BSD-3-Clause
// A configuration as the C ABI's parameter struct (ehs_rt.h): for ehs_config_create_* and for
// `ehs export --format c`. The fields are the C ABI's own mapping (the descriptions walked
// against the generated table, src/rt/c_abi/c_abi_map.hpp), so every field of the struct is covered;
// each field's unit and scenario key come from the descriptions.
#pragma once

#include <string>
#include <vector>

#include "ehs/config/controller_config.hpp"
#include "ehs/rt/ehs_rt.h"

namespace ehs::config {

struct CField {
  std::string type;   ///< "double" or "int"
  std::string name;   ///< the C field name
  std::string value;  ///< a C99 initializer that reads back to the same value (NAN, INFINITY too)
  std::string unit;   ///< the unit of its scenario key, "-" if dimensionless
  std::string key;    ///< its scenario key, or a description for fields that have none
};

struct CParams {
  std::string struct_name;      ///< e.g. "ehs_rt_backstepping_params"
  std::string create_function;  ///< e.g. "ehs_rt_create_backstepping"
  std::vector<CField> fields;   ///< in struct order, after struct_size
};

/// The C struct of the configuration's controller (controller.type). Assumes validate(c) is empty.
[[nodiscard]] CParams c_params(const ControllerConfig& c);

/// Translates the configuration into its C struct and calls the C ABI's create function.
ehs_rt_status create_through_c_abi(const ControllerConfig& c, ehs_rt_controller** out, char* err, std::size_t err_size);

}  // namespace ehs::config

// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/axis_controller.hpp"

namespace ehs::rt {

const char* status_name(Status s) noexcept {
  switch (s) {
    case Status::Ok: return "ok";
    case Status::Saturated: return "saturated";
    case Status::Recovered: return "recovered";
    case Status::LateSample: return "late_sample";
    case Status::EarlySample: return "early_sample";
    case Status::Disabled: return "disabled";
    case Status::NonFinitePosition: return "non_finite_position";
    case Status::OutOfStroke: return "out_of_stroke";
    case Status::TimeNotAdvancing: return "time_not_advancing";
    case Status::NonFinitePressure: return "non_finite_pressure";
    case Status::NonFiniteCommand: return "non_finite_command";
    case Status::TimeJump: return "time_jump";
  }
  return "unknown";
}

}  // namespace ehs::rt

#include "ehs/rt/backstepping.hpp"

#include <cmath>

namespace ehs::rt {

std::string BacksteppingGains::validate() const {
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!pos(k1)) return "controller.k1: must be finite and > 0";
  if (!pos(k2)) return "controller.k2: must be finite and > 0";
  if (!pos(k3)) return "controller.k3: must be finite and > 0";
  if (!std::isfinite(k4) || k4 < 0.0) return "controller.k4: must be finite and >= 0 (0 disables the nonlinear gain)";
  if (!pos(v)) return "controller.v: must be finite and > 0";
  if (std::isnan(kd_max_rad_s) || kd_max_rad_s < 0.0) return "controller.kd_max_rad_s: must be >= 0";
  return {};
}

}  // namespace ehs::rt

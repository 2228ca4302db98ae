// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/sim/sensors.hpp"

#include <cmath>
#include <numbers>

namespace ehs::sim {

double quantize(double x, double lo, double hi, int bits) noexcept {
  if (bits <= 0) return x;
  const double levels = std::ldexp(1.0, bits);  // 2^bits, exact
  const double q = (hi - lo) / levels;
  double code = std::floor((x - lo) / q + 0.5);  // nearest level, ties up
  if (!(code >= 0.0)) code = 0.0;                // also maps NaN to the lowest code
  if (code > levels - 1.0) code = levels - 1.0;
  return lo + code * q;
}

std::string PositionSensorParams::validate(std::string_view prefix) const {
  if (auto e = param::check(*this, prefix); !e.empty()) return e;
  if (!(adc_min_m < adc_max_m)) {
    return param::join(prefix, "adc_min_m") + ": must be < " + param::join(prefix, "adc_max_m") + " (got " +
           param::format_number(adc_min_m) + " >= " + param::format_number(adc_max_m) + ")";
  }
  return {};
}

double PositionSensorParams::measure(double x_m, double n) const noexcept {
  return quantize(x_m + noise_std_m * n, adc_min_m, adc_max_m, adc_bits);
}

double PressureSensorParams::measure(double p_Pa, double n, double Ps_Pa) const noexcept {
  return quantize(p_Pa + noise_std_Pa * n, -Ps_Pa, Ps_Pa, adc_bits);
}

double ValveDriveParams::apply(double u_mA) const noexcept {
  double u = quantize(u_mA, -dac_range_mA, dac_range_mA, dac_bits);
  if (rated_current_mA > 0.0) {
    if (u > rated_current_mA) u = rated_current_mA;
    if (u < -rated_current_mA) u = -rated_current_mA;
  }
  return u;
}

bool ValveDriveParams::saturates(double u_mA) const noexcept {
  if (rated_current_mA <= 0.0) return false;
  return std::abs(quantize(u_mA, -dac_range_mA, dac_range_mA, dac_bits)) > rated_current_mA;
}

GaussianNoise::GaussianNoise(std::uint64_t seed) noexcept : gen_(seed) {}

double GaussianNoise::next() noexcept {
  if (has_spare_) {
    has_spare_ = false;
    return spare_;
  }
  // Two uniforms from the top 53 bits; u1 in (0, 1] so that log(u1) is finite.
  const double u1 = (static_cast<double>(gen_() >> 11) + 1.0) * 0x1.0p-53;
  const double u2 = static_cast<double>(gen_() >> 11) * 0x1.0p-53;
  const double r = std::sqrt(-2.0 * std::log(u1));
  const double a = 2.0 * std::numbers::pi * u2;
  spare_ = r * std::sin(a);
  has_spare_ = true;
  return r * std::cos(a);
}

std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) noexcept {
  std::uint64_t z = seed + (stream + 1) * 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace ehs::sim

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

namespace {
bool finite_nonneg(double v) { return std::isfinite(v) && v >= 0.0; }
bool bits_ok(int b) { return b >= 0 && b <= kMaxConverterBits; }
}  // namespace

std::string PositionSensorParams::validate() const {
  if (!bits_ok(adc_bits)) return "sensors.position.adc_bits: must be in 0..31 (0 = ideal)";
  if (!std::isfinite(adc_min_m) || !std::isfinite(adc_max_m) || adc_min_m >= adc_max_m) {
    return "sensors.position.adc_min_m/sensors.position.adc_max_m: must be finite with adc_min_m < adc_max_m";
  }
  if (!finite_nonneg(noise_std_m)) return "sensors.position.noise_std_m: must be finite and >= 0";
  return {};
}

double PositionSensorParams::measure(double x_m, double n) const noexcept {
  return quantize(x_m + noise_std_m * n, adc_min_m, adc_max_m, adc_bits);
}

std::string PressureSensorParams::validate() const {
  if (!finite_nonneg(noise_std_Pa)) return "sensors.pressure.noise_std_Pa: must be finite and >= 0";
  if (!bits_ok(adc_bits)) return "sensors.pressure.adc_bits: must be in 0..31 (0 = ideal)";
  return {};
}

double PressureSensorParams::measure(double p_Pa, double n, double Ps_Pa) const noexcept {
  return quantize(p_Pa + noise_std_Pa * n, -Ps_Pa, Ps_Pa, adc_bits);
}

std::string ValveDriveParams::validate() const {
  if (!bits_ok(dac_bits)) return "actuator.dac_bits: must be in 0..31 (0 = ideal)";
  if (!std::isfinite(dac_range_mA) || dac_range_mA <= 0.0) return "actuator.dac_range_mA: must be finite and > 0";
  if (!finite_nonneg(rated_current_mA)) return "actuator.rated_current_mA: must be finite and >= 0 (0 = no limit)";
  return {};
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

std::string SpoolParams::validate() const {
  if (order < 0 || order > 2) return "actuator.spool_order: must be 0 (ideal), 1 or 2";
  // Checked whatever the order: a NaN is never a sensible setting, even an unused one.
  if (!std::isfinite(bandwidth_Hz) || bandwidth_Hz <= 0.0) {
    return "actuator.spool_bandwidth_Hz: must be finite and > 0";
  }
  if (!std::isfinite(damping) || damping <= 0.0) {
    return "actuator.spool_damping: must be finite and > 0";
  }
  return {};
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

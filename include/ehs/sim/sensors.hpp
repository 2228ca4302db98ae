// SPDX-License-Identifier: BSD-3-Clause
// Sensor and actuator models of the sampled-data simulation. Each model is a
// plain struct whose defaults mean "ideal", with validate() naming the setting and the rule.
//
//   position:  y = ADC(F(x1) + n_y),       n_y ~ N(0, noise_std_m^2), F the optional low-pass
//   pressure:  p = ADC_P(P_L + n_p),       n_p ~ N(0, noise_std_Pa^2), ADC_P over +-P_s
//   command:   u = SAT(DAC(u_controller))  DAC over +-dac_range_mA, SAT at +-rated_current_mA
//   spool:     order 0: i = u;  order 1: tau di/dt = u - i, tau = 1/(2 pi f_b);
//              order 2: d2i/dt2 = w^2 (u - i) - 2 zeta w di/dt, w = 2 pi f_b
//
// ADCs and the DAC round to the nearest of 2^bits levels lo + c q, c = 0 .. 2^bits - 1,
// q = (hi - lo) / 2^bits (mid-tread: for a symmetric range 0 is a level), ties rounded up,
// and clip at the end codes. bits = 0 means ideal: no rounding and no clipping.
// The spool's output i is the equivalent valve current [mA] that enters the flow equation (1).
// Noise comes from std::mt19937_64 and a hand-written Box-Muller transform, so a given seed gives
// the same stream, bit for bit, whatever standard library provides <random>'s distributions.
#pragma once

#include <cstdint>
#include <random>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"

namespace ehs::sim {

/// Mid-tread quantiser of `bits` bits over [lo, hi] (see header comment). bits = 0: returns x.
[[nodiscard]] double quantize(double x, double lo, double hi, int bits) noexcept;

/// Largest ADC/DAC resolution accepted by validate().
inline constexpr int kMaxConverterBits = 31;

/// Position measurement: additive Gaussian noise, then the position ADC.
struct PositionSensorParams {
  int adc_bits = 0;            ///< resolution; 0 = ideal (no quantisation, no clipping)
  double adc_min_m = -0.043;   ///< lower end of the ADC range [m]
  double adc_max_m = 0.043;    ///< upper end of the ADC range [m]
  double noise_std_m = 0.0;    ///< standard deviation of the additive noise [m]; 0 = none
  double filter_Hz = 0.0;      ///< first-order low-pass of the sensor electronics [Hz]; 0 = none

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.integer(self.adc_bits, {"adc_bits", "bit", "position ADC resolution"}, closed(0, kMaxConverterBits, "0 = ideal"));
    v.number(self.adc_min_m, {"adc_min_m", "m", "lower end of the position ADC range"}, finite("< adc_max_m"));
    v.number(self.adc_max_m, {"adc_max_m", "m", "upper end of the position ADC range"}, finite("> adc_min_m"));
    v.number(self.noise_std_m, {"noise_std_m", "m", "std of additive Gaussian position noise"}, non_negative());
    v.number(self.filter_Hz,
             {"filter_Hz", "Hz",
              "corner of a first-order low-pass in the sensor electronics (e.g. an LVDT demodulator), before the "
              "ADC, discretised at the sample time (exact pole, unit DC gain); sampled mode"},
             non_negative("0 = none"));
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const;
  /// The measured value for true position x and a standard normal draw n.
  [[nodiscard]] double measure(double x_m, double n) const noexcept;
};

/// Load-pressure measurement: additive Gaussian noise, then an optional ADC over +-P_s
/// (P_s of the nominal plant: the sensor is sized for the design supply pressure).
struct PressureSensorParams {
  bool enabled = true;         ///< false: the controller gets NaN ("not measured")
  double noise_std_Pa = 0.0;   ///< standard deviation of the additive noise [Pa]; 0 = none
  int adc_bits = 0;            ///< resolution over [-P_s, P_s]; 0 = ideal

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.flag(self.enabled, {"enabled", "-", "a load-pressure sensor is fitted (else the controller gets NaN)"});
    v.number(self.noise_std_Pa, {"noise_std_Pa", "Pa", "std of additive Gaussian pressure noise"}, non_negative());
    v.integer(self.adc_bits, {"adc_bits", "bit", "pressure ADC resolution over +-P_s"},
              closed(0, kMaxConverterBits, "0 = ideal"));
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
  [[nodiscard]] double measure(double p_Pa, double n, double Ps_Pa) const noexcept;
};

/// The current command path from the controller to the valve: DAC, then the amplifier's limit.
struct ValveDriveParams {
  int dac_bits = 0;                ///< DAC resolution over [-dac_range_mA, dac_range_mA]; 0 = ideal
  double dac_range_mA = 50.0;      ///< DAC full scale [mA]
  double rated_current_mA = 0.0;   ///< amplifier saturation [mA]; 0 = none

  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.integer(self.dac_bits, {"dac_bits", "bit", "current DAC resolution"}, closed(0, kMaxConverterBits, "0 = ideal"));
    v.number(self.dac_range_mA, {"dac_range_mA", "mA", "DAC full scale +-range"}, positive());
    v.number(self.rated_current_mA, {"rated_current_mA", "mA", "amplifier saturation of the valve current"},
             non_negative("0 = none"));
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
  /// The current that reaches the valve coil for a controller command u.
  [[nodiscard]] double apply(double u_mA) const noexcept;
  /// True if apply(u) was clipped by the rated current.
  [[nodiscard]] bool saturates(double u_mA) const noexcept;
};

/// Servo-valve spool dynamics between the coil current and the flow equation (1).
struct SpoolParams {
  int order = 0;                ///< 0 = ideal (i = u), 1 = first order, 2 = second order
  double bandwidth_Hz = 200.0;  ///< f_b: corner (order 1) or natural (order 2) frequency [Hz]
  double damping = 0.7;         ///< zeta, order 2 only [-]

  /// Every field is checked whatever the order: a NaN is never a sensible setting.
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    using namespace param;
    v.integer(self.order, {"order", "-", "servo-valve spool dynamics: 0 ideal (1), 1st or 2nd order"}, closed(0, 2));
    v.number(self.bandwidth_Hz, {"bandwidth_Hz", "Hz", "spool corner (order 1) or natural (order 2) frequency"},
             positive());
    v.number(self.damping, {"damping", "-", "spool damping ratio (order 2)"}, positive());
  }
  [[nodiscard]] std::string validate(std::string_view prefix = {}) const { return param::check(*this, prefix); }
};

/// d/dt of the spool state s = (i [mA], di/dt [mA/s]) for coil current u [mA], with
/// omega = 2 pi bandwidth_Hz. Order 0 has no state (zeros); order 1 uses s[0] only.
inline void spool_derivative(const SpoolParams& p, double omega_rad_s, const double s[2], double u_mA,
                                           double ds[2]) noexcept {
  switch (p.order) {
    case 1:
      ds[0] = omega_rad_s * (u_mA - s[0]);
      ds[1] = 0.0;
      return;
    case 2:
      ds[0] = s[1];
      ds[1] = omega_rad_s * omega_rad_s * (u_mA - s[0]) - 2.0 * p.damping * omega_rad_s * s[1];
      return;
    default:
      ds[0] = 0.0;
      ds[1] = 0.0;
  }
}

/// Standard normal draws: std::mt19937_64 and the Box-Muller transform (both values used).
class GaussianNoise {
 public:
  explicit GaussianNoise(std::uint64_t seed) noexcept;
  [[nodiscard]] double next() noexcept;

 private:
  std::mt19937_64 gen_;
  double spare_ = 0.0;
  bool has_spare_ = false;
};

/// A well-mixed seed for stream `stream` of scenario seed `seed` (SplitMix64), so that the
/// position and pressure noise are independent and each does not depend on the other's use.
[[nodiscard]] std::uint64_t stream_seed(std::uint64_t seed, std::uint64_t stream) noexcept;

}  // namespace ehs::sim

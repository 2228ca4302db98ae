// SPDX-License-Identifier: BSD-3-Clause
// Sensor and actuator models: hand-computed converter codes, clipping, saturation, spool
// derivative, the Gaussian stream, and every validate() rule.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>

#include "ehs/sim/sensors.hpp"

using namespace ehs::sim;

// 3 bits over [-1, 1]: q = 0.25, levels -1, -0.75, ..., 0.75 (codes 0..7). All values exact in binary.
TEST(Sensors, QuantizeHandComputedCodes) {
  EXPECT_EQ(quantize(0.0, -1.0, 1.0, 3), 0.0);      // mid-tread: 0 is a level (code 4)
  EXPECT_EQ(quantize(0.1, -1.0, 1.0, 3), 0.0);      // 4.4 -> 4
  EXPECT_EQ(quantize(0.125, -1.0, 1.0, 3), 0.25);   // 4.5 -> 5 (ties up)
  EXPECT_EQ(quantize(0.3, -1.0, 1.0, 3), 0.25);     // 5.2 -> 5
  EXPECT_EQ(quantize(0.38, -1.0, 1.0, 3), 0.5);     // 5.52 -> 6
  EXPECT_EQ(quantize(-0.3, -1.0, 1.0, 3), -0.25);   // 2.8 -> 3
  EXPECT_EQ(quantize(-0.125, -1.0, 1.0, 3), 0.0);   // 3.5 -> 4
  EXPECT_EQ(quantize(0.8, -1.0, 1.0, 3), 0.75);     // 7.2 -> 7
  EXPECT_EQ(quantize(0.9, -1.0, 1.0, 3), 0.75);     // 7.6 -> 8, clipped to code 7
  EXPECT_EQ(quantize(5.0, -1.0, 1.0, 3), 0.75);     // clipped at the top
  EXPECT_EQ(quantize(-1.0, -1.0, 1.0, 3), -1.0);    // code 0
  EXPECT_EQ(quantize(-7.0, -1.0, 1.0, 3), -1.0);    // clipped at the bottom
  EXPECT_EQ(quantize(0.9, -1.0, 1.0, 0), 0.9);      // 0 bits: ideal
  EXPECT_EQ(quantize(7.0, -1.0, 1.0, 0), 7.0);      // ideal: no clipping either
}

// The experiment's ADC: 12 bits on +-0.043 m, LSB = 0.086 / 4096 = 20.99609375 um.
TEST(Sensors, PositionAdcTwelveBits) {
  PositionSensorParams s;
  s.adc_bits = 12;
  const double q = 2.099609375e-5;
  EXPECT_EQ(s.measure(0.0, 0.0), 0.0);
  EXPECT_EQ(s.measure(1.0e-5, 0.0), 0.0);
  EXPECT_NEAR(s.measure(1.1e-5, 0.0), q, 1e-17);
  EXPECT_NEAR(s.measure(-1.1e-5, 0.0), -q, 1e-17);
  EXPECT_NEAR(s.measure(0.0429, 0.0), -0.043 + 4091 * q, 1e-15);  // 0.04289501953125
  EXPECT_NEAR(s.measure(0.05, 0.0), 0.043 - q, 1e-15);            // clipped at code 4095
  EXPECT_EQ(s.measure(-0.05, 0.0), -0.043);                       // clipped at code 0
  // Noise enters before the converter: std 1e-5 m times a draw of 1.5 moves 1.2e-5 m by one LSB.
  s.noise_std_m = 1e-5;
  EXPECT_NEAR(s.measure(-0.3e-5, 1.5), q, 1e-17);
  PositionSensorParams ideal;
  EXPECT_EQ(ideal.measure(0.0123, 0.0), 0.0123);
}

TEST(Sensors, PressureSensorNoiseThenAdcOverSupply) {
  PressureSensorParams p;
  EXPECT_EQ(p.measure(3.2e6, 0.0, 12e6), 3.2e6);
  p.noise_std_Pa = 1e4;
  EXPECT_EQ(p.measure(3.2e6, -2.0, 12e6), 3.2e6 - 2e4);
  p.noise_std_Pa = 0.0;
  p.adc_bits = 4;  // q = 24e6 / 16 = 1.5e6 Pa, levels -12e6 + c 1.5e6
  EXPECT_EQ(p.measure(3.2e6, 0.0, 12e6), 3.0e6);    // 10.13 -> 10
  EXPECT_EQ(p.measure(3.8e6, 0.0, 12e6), 4.5e6);    // 10.53 -> 11
  EXPECT_EQ(p.measure(20e6, 0.0, 12e6), 10.5e6);    // clipped at code 15
  EXPECT_EQ(p.measure(-20e6, 0.0, 12e6), -12e6);
}

// 8-bit DAC over +-50 mA: q = 100/256 = 0.390625 mA; then the rated current.
TEST(Sensors, DacThenSaturation) {
  ValveDriveParams d;
  EXPECT_EQ(d.apply(123.4), 123.4);  // ideal: no DAC, no limit
  EXPECT_FALSE(d.saturates(123.4));
  d.dac_bits = 8;
  EXPECT_EQ(d.apply(10.0), 10.15625);    // 153.6 -> 154
  EXPECT_EQ(d.apply(-0.1), 0.0);         // 127.744 -> 128
  EXPECT_EQ(d.apply(0.2), 0.390625);     // 128.512 -> 129
  EXPECT_EQ(d.apply(60.0), 49.609375);   // code 255
  EXPECT_EQ(d.apply(-60.0), -50.0);      // code 0
  d.dac_bits = 0;
  d.rated_current_mA = 30.0;
  EXPECT_EQ(d.apply(40.0), 30.0);
  EXPECT_EQ(d.apply(-40.0), -30.0);
  EXPECT_EQ(d.apply(29.0), 29.0);
  EXPECT_TRUE(d.saturates(-40.0));
  EXPECT_FALSE(d.saturates(29.0));
  d.dac_bits = 8;
  EXPECT_EQ(d.apply(29.9), 30.0);  // the DAC gives 30.078125, then the limit
  EXPECT_TRUE(d.saturates(29.9));
}

TEST(Sensors, SpoolDerivative) {
  SpoolParams p;
  const double s[2] = {2.0, 100.0};
  double ds[2] = {1, 1};
  spool_derivative(p, 10.0, s, 5.0, ds);
  EXPECT_EQ(ds[0], 0.0);
  EXPECT_EQ(ds[1], 0.0);
  p.order = 1;
  spool_derivative(p, 10.0, s, 5.0, ds);
  EXPECT_EQ(ds[0], 30.0);  // (5 - 2) / tau, 1/tau = 10
  EXPECT_EQ(ds[1], 0.0);
  p.order = 2;
  p.damping = 0.5;
  spool_derivative(p, 10.0, s, 5.0, ds);
  EXPECT_EQ(ds[0], 100.0);
  EXPECT_EQ(ds[1], 100.0 * 3.0 - 2.0 * 0.5 * 10.0 * 100.0);
}

TEST(Sensors, GaussianNoiseIsSeededAndStandard) {
  GaussianNoise a(123), b(123), c(124);
  bool differs = false;
  for (int i = 0; i < 1000; ++i) {
    const double x = a.next();
    EXPECT_EQ(x, b.next());
    differs = differs || x != c.next();
  }
  EXPECT_TRUE(differs);
  // 200000 draws: mean and variance within 5 sigma of their sampling distributions.
  GaussianNoise g(stream_seed(2024, 0));
  const int n = 200000;
  double sum = 0, sum2 = 0, sum4 = 0;
  for (int i = 0; i < n; ++i) {
    const double x = g.next();
    ASSERT_TRUE(std::isfinite(x));
    sum += x;
    sum2 += x * x;
    sum4 += x * x * x * x;
  }
  EXPECT_LT(std::abs(sum / n), 5.0 / std::sqrt(n));
  EXPECT_LT(std::abs(sum2 / n - 1.0), 5.0 * std::sqrt(2.0 / n));
  EXPECT_LT(std::abs(sum4 / n - 3.0), 5.0 * std::sqrt(96.0 / n));  // kurtosis of a normal
}

TEST(Sensors, StreamSeedsDiffer) {
  std::set<std::uint64_t> seen;
  for (std::uint64_t seed = 0; seed < 4; ++seed) {
    for (std::uint64_t stream = 0; stream < 4; ++stream) seen.insert(stream_seed(seed, stream));
  }
  EXPECT_EQ(seen.size(), 16u);
  EXPECT_EQ(stream_seed(5, 1), stream_seed(5, 1));
}

TEST(Sensors, ValidateNamesEverySettingAndRule) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(PositionSensorParams{}.validate(), "");
  EXPECT_EQ(PressureSensorParams{}.validate(), "");
  EXPECT_EQ(ValveDriveParams{}.validate(), "");
  EXPECT_EQ(SpoolParams{}.validate(), "");

  // Standalone the fields are named by their struct; a scenario passes the section's key path.
  PositionSensorParams p;
  p.adc_bits = -1;
  EXPECT_EQ(p.validate(), "adc_bits: must be in 0..31 (0 = ideal) (got -1)");
  EXPECT_EQ(p.validate("sensors.position."), "sensors.position.adc_bits: must be in 0..31 (0 = ideal) (got -1)");
  p.adc_bits = 32;
  EXPECT_EQ(p.validate(), "adc_bits: must be in 0..31 (0 = ideal) (got 32)");
  p.adc_bits = 31;
  EXPECT_EQ(p.validate(), "");
  p = {};
  p.adc_min_m = 0.043;
  EXPECT_EQ(p.validate("sensors.position."),
            "sensors.position.adc_min_m: must be < sensors.position.adc_max_m (got 0.043 >= 0.043)");
  p = {};
  p.adc_max_m = nan;
  EXPECT_EQ(p.validate(), "adc_max_m: must be finite (> adc_min_m) (got nan)");
  p = {};
  p.noise_std_m = -1e-6;
  EXPECT_EQ(p.validate(), "noise_std_m: must be finite and >= 0 (got -1e-06)");
  p.noise_std_m = INFINITY;
  EXPECT_EQ(p.validate(), "noise_std_m: must be finite and >= 0 (got inf)");

  PressureSensorParams s;
  s.noise_std_Pa = nan;
  EXPECT_EQ(s.validate("sensors.pressure."), "sensors.pressure.noise_std_Pa: must be finite and >= 0 (got nan)");
  s = {};
  s.adc_bits = 40;
  EXPECT_EQ(s.validate(), "adc_bits: must be in 0..31 (0 = ideal) (got 40)");

  ValveDriveParams d;
  d.dac_bits = -2;
  EXPECT_EQ(d.validate("actuator."), "actuator.dac_bits: must be in 0..31 (0 = ideal) (got -2)");
  d = {};
  d.dac_range_mA = -1.0;
  EXPECT_EQ(d.validate(), "dac_range_mA: must be finite and > 0 (got -1)");
  d = {};
  d.rated_current_mA = -5.0;
  EXPECT_EQ(d.validate(), "rated_current_mA: must be finite and >= 0 (0 = none) (got -5)");
  d.rated_current_mA = nan;
  EXPECT_EQ(d.validate(), "rated_current_mA: must be finite and >= 0 (0 = none) (got nan)");

  SpoolParams sp;
  sp.order = -1;
  EXPECT_EQ(sp.validate("actuator.spool."), "actuator.spool.order: must be in 0..2 (got -1)");
  sp.order = 3;
  EXPECT_EQ(sp.validate(), "order: must be in 0..2 (got 3)");
  sp.order = 0;
  sp.bandwidth_Hz = -1.0;
  // Refused even where the order does not use it: a bad value is never a sensible setting.
  EXPECT_EQ(sp.validate(), "bandwidth_Hz: must be finite and > 0 (got -1)");
  sp.order = 1;
  EXPECT_EQ(sp.validate(), "bandwidth_Hz: must be finite and > 0 (got -1)");
  sp.bandwidth_Hz = 100.0;
  sp.damping = 0.0;
  EXPECT_EQ(sp.validate(), "damping: must be finite and > 0 (got 0)");  // even at order 1
  sp.order = 2;
  EXPECT_EQ(sp.validate(), "damping: must be finite and > 0 (got 0)");
  sp.damping = nan;
  EXPECT_EQ(sp.validate(), "damping: must be finite and > 0 (got nan)");
}

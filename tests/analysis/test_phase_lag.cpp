// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "ehs/analysis/phase_lag.hpp"

using ehs::analysis::phase_lag_s;
using ehs::analysis::PhaseLagOptions;

namespace {

struct Signals {
  std::vector<double> t, r, y;
};

// r = A sin(w t), y = g A sin(w (t - delay)) + offset: a delayed, scaled, offset sine.
Signals delayed_sine(double Ts, double duration, double f_Hz, double delay_s, double gain = 1.0,
                     double offset = 0.0) {
  Signals s;
  const double w = 2.0 * std::numbers::pi * f_Hz;
  const auto n = static_cast<std::size_t>(std::lround(duration / Ts)) + 1;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * Ts;
    s.t.push_back(t);
    s.r.push_back(0.02 * std::sin(w * t));
    s.y.push_back(gain * 0.02 * std::sin(w * (t - delay_s)) + offset);
  }
  return s;
}

}  // namespace

// What the phase lag promises: a known delay of a synthetic delayed sine, including fractional
// samples, is recovered to within a tenth of a sample.
TEST(PhaseLag, RecoversKnownDelayWithinATenthOfASample) {
  const double Ts = 1e-3;
  for (double delay_samples : {0.0, 0.3, 1.0, 2.5, 7.77, 42.0, 130.4, 170.9}) {
    for (double f : {0.5, 2.0}) {
      const Signals s = delayed_sine(Ts, 4.0, f, delay_samples * Ts, 0.8, 1e-3);
      // The search range must stay within half a period (a sine is ambiguous by whole periods).
      const double lag = phase_lag_s(s.t, s.r, s.y, PhaseLagOptions{0.4 / f});
      EXPECT_NEAR(lag / Ts, delay_samples, 0.1) << "delay " << delay_samples << " samples, f " << f;
    }
  }
}

TEST(PhaseLag, CoarseSamplingAndLeadGiveNegativeLag) {
  const double Ts = 0.01;  // 100 samples per period at 1 Hz
  const Signals s = delayed_sine(Ts, 5.0, 1.0, -0.0437);
  EXPECT_NEAR(phase_lag_s(s.t, s.r, s.y) / Ts, -4.37, 0.1);
}

TEST(PhaseLag, UndefinedCasesGiveNaN) {
  const double Ts = 1e-3;
  Signals s = delayed_sine(Ts, 2.0, 0.5, 0.0);
  std::vector<double> flat(s.t.size(), 0.01);
  EXPECT_TRUE(std::isnan(phase_lag_s(s.t, flat, s.y)));
  EXPECT_TRUE(std::isnan(phase_lag_s(s.t, s.r, flat)));
  // The true lag (0.3 s) is beyond a 0.1 s search range: the peak sits on the edge.
  s = delayed_sine(Ts, 4.0, 0.5, 0.3);
  EXPECT_TRUE(std::isnan(phase_lag_s(s.t, s.r, s.y, PhaseLagOptions{0.1})));
  EXPECT_NEAR(phase_lag_s(s.t, s.r, s.y, PhaseLagOptions{0.5}), 0.3, 1e-4);
}

TEST(PhaseLag, BadInputIsRejectedWithTheRule) {
  const Signals s = delayed_sine(1e-3, 1.0, 0.5, 0.0);
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  std::vector<double> shorter(s.r.begin(), s.r.end() - 1);
  EXPECT_NE(message([&] { (void)phase_lag_s(s.t, shorter, s.y); }).find("same length"), std::string::npos);
  std::vector<double> two{0.0, 1e-3};
  EXPECT_NE(message([&] { (void)phase_lag_s(two, two, two); }).find("at least 3 samples"), std::string::npos);
  std::vector<double> t = s.t;
  t[10] += 2e-4;
  EXPECT_NE(message([&] { (void)phase_lag_s(t, s.r, s.y); }).find("uniformly spaced"), std::string::npos);
  std::vector<double> backwards(s.t.rbegin(), s.t.rend());
  EXPECT_NE(message([&] { (void)phase_lag_s(backwards, s.r, s.y); }).find("increasing"), std::string::npos);
  EXPECT_NE(message([&] { (void)phase_lag_s(s.t, s.r, s.y, PhaseLagOptions{-1.0}); }).find("max_lag_s must be finite"),
            std::string::npos);
  EXPECT_NE(message([&] { (void)phase_lag_s(s.t, s.r, s.y, PhaseLagOptions{1e-4}); }).find("at least one sample"),
            std::string::npos);
  EXPECT_NE(message([&] { (void)phase_lag_s(s.t, s.r, s.y, PhaseLagOptions{5.0}); }).find("3 overlapping"),
            std::string::npos);
}

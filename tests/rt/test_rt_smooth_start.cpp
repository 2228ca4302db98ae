// SPDX-License-Identifier: BSD-3-Clause
// The smooth start of the built-in reference (reference.hpp): x1d starts at rest, its three
// derivatives are those of its value (central differences), and from smooth_start_s on it is the
// plain reference.
#include <gtest/gtest.h>

#include <cmath>

#include "ehs/rt/reference.hpp"

using namespace ehs::rt;

namespace {
ReferenceParams sine(double T) {
  ReferenceParams p;
  p.amplitude_m = 0.02;
  p.frequency_Hz = 2.0;
  p.smooth_start_s = T;
  return p;
}
}  // namespace

TEST(RtSmoothStart, StartsAtRestAndJoinsThePlainReference) {
  const Reference r(sine(0.25));
  const ReferenceSample s0 = r.at(0.0);
  EXPECT_EQ(s0.r, 0.0);
  EXPECT_EQ(s0.rd, 0.0);
  EXPECT_EQ(s0.rdd, 0.0);
  EXPECT_EQ(s0.rddd, 0.0);
  EXPECT_EQ(r.at(-1.0).rd, 0.0);
  const Reference plain(sine(0.0));
  EXPECT_GT(plain.at(0.0).rd, 0.2);  // the plain sine starts at full speed (0.25 m/s)
  for (double t : {0.25, 0.3, 1.0}) {
    const ReferenceSample a = r.at(t), b = plain.at(t);
    EXPECT_EQ(a.r, b.r);
    EXPECT_EQ(a.rddd, b.rddd);
  }
  // Continuous up to the third derivative at T (the smoothstep's derivatives vanish there).
  const ReferenceSample below = r.at(0.25 - 1e-9), above = r.at(0.25 + 1e-9);
  EXPECT_NEAR(below.r, above.r, 1e-9);
  EXPECT_NEAR(below.rd, above.rd, 1e-7);
  EXPECT_NEAR(below.rdd, above.rdd, 1e-5);
  EXPECT_NEAR(below.rddd, above.rddd, 1e-3 * std::fabs(above.rddd) + 1e-3);
}

TEST(RtSmoothStart, DerivativesMatchCentralDifferences) {
  const Reference r(sine(0.25));
  const double h = 1e-6;
  for (double t = 0.01; t < 0.25; t += 0.017) {
    const ReferenceSample a = r.at(t), m = r.at(t - h), p = r.at(t + h);
    EXPECT_NEAR(a.rd, (p.r - m.r) / (2 * h), 1e-6 * (std::fabs(a.rd) + 1e-3)) << t;
    EXPECT_NEAR(a.rdd, (p.rd - m.rd) / (2 * h), 1e-6 * (std::fabs(a.rdd) + 1e-2)) << t;
    EXPECT_NEAR(a.rddd, (p.rdd - m.rdd) / (2 * h), 1e-6 * (std::fabs(a.rddd) + 1e-1)) << t;
  }
}

TEST(RtSmoothStart, RefusesANegativeDuration) {
  ReferenceParams p = sine(-0.1);
  const std::string e = p.validate("reference.");
  EXPECT_NE(e.find("reference.smooth_start_s"), std::string::npos) << e;
}

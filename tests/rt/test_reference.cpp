// SPDX-License-Identifier: BSD-3-Clause
// rt::Reference: sine and smoothed step, their first three derivatives, validate().
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "ehs/rt/reference.hpp"
#include "support/test_support.hpp"

using ehs::rt::Reference;
using ehs::rt::ReferenceKind;
using ehs::rt::ReferenceParams;
using ehs::rt::ReferenceSample;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

constexpr double kPi = std::numbers::pi;

ReferenceParams sine(double A, double f, double phase, double offset) {
  ReferenceParams p;
  p.kind = ReferenceKind::Sine;
  p.amplitude_m = A;
  p.frequency_Hz = f;
  p.phase_rad = phase;
  p.offset_m = offset;
  return p;
}

ReferenceParams step(double A, double offset, double t0, double w) {
  ReferenceParams p;
  p.kind = ReferenceKind::SmoothedStep;
  p.amplitude_m = A;
  p.offset_m = offset;
  p.step_time_s = t0;
  p.filter_bandwidth_rad_s = w;
  return p;
}

// Each derivative of the sample against a five-point central difference of the one below it.
// `scale[k]` is the magnitude of the k-th derivative (A w^k), so the tolerance is relative.
void expect_derivatives_match(const Reference& ref, double t, double h, const double (&scale)[4], double rel) {
  using ehs::test::central_difference;
  const ReferenceSample s = ref.at(t);
  const double d1 = central_difference([&](double x) { return ref.at(x).r; }, t, h);
  const double d2 = central_difference([&](double x) { return ref.at(x).rd; }, t, h);
  const double d3 = central_difference([&](double x) { return ref.at(x).rdd; }, t, h);
  EXPECT_NEAR(s.rd, d1, rel * scale[1]) << "t = " << t;
  EXPECT_NEAR(s.rdd, d2, rel * scale[2]) << "t = " << t;
  EXPECT_NEAR(s.rddd, d3, rel * scale[3]) << "t = " << t;
}

}  // namespace

// Tier 1: the sine at known points, by hand. 0.02 sin(pi t) is the reference of Fig. 1.
TEST(Reference, SineAtKnownPoints) {
  const Reference ref(sine(0.02, 0.5, 0.0, 0.0));
  const double w = kPi;
  ReferenceSample s = ref.at(0.0);
  EXPECT_EQ(s.r, 0.0);
  EXPECT_DOUBLE_EQ(s.rd, 0.02 * w);
  EXPECT_EQ(s.rdd, 0.0);
  EXPECT_DOUBLE_EQ(s.rddd, -0.02 * w * w * w);
  s = ref.at(0.5);  // quarter period: the crest
  EXPECT_DOUBLE_EQ(s.r, 0.02);
  EXPECT_NEAR(s.rd, 0.0, 1e-17);
  EXPECT_DOUBLE_EQ(s.rdd, -0.02 * w * w);
  EXPECT_NEAR(s.rddd, 0.0, 1e-15);

  // Phase and offset: 0.01 + 0.03 sin(2 pi 2 t + pi/2) = 0.01 + 0.03 cos(4 pi t).
  const Reference shifted(sine(0.03, 2.0, kPi / 2.0, 0.01));
  s = shifted.at(0.0);
  EXPECT_DOUBLE_EQ(s.r, 0.04);
  EXPECT_NEAR(s.rd, 0.0, 1e-15);
  EXPECT_DOUBLE_EQ(s.rdd, -0.03 * 16.0 * kPi * kPi);
  s = shifted.at(0.125);  // 4 pi t = pi/2
  EXPECT_NEAR(s.r, 0.01, 1e-17);
  EXPECT_DOUBLE_EQ(s.rd, -0.03 * 4.0 * kPi);

  // Zero frequency is a constant.
  const Reference dc(sine(0.02, 0.0, kPi / 6.0, 0.005));
  s = dc.at(3.7);
  EXPECT_DOUBLE_EQ(s.r, 0.005 + 0.01);
  EXPECT_EQ(s.rd, 0.0);
  EXPECT_EQ(s.rdd, 0.0);
  EXPECT_EQ(s.rddd, 0.0);
}

// Tier 1: the smoothed step by hand. r(t) = r0 + A (1 - e^-tau (1 + tau + tau^2/2 + tau^3/6)),
// tau = w (t - t0): r(t0) = offset with all derivatives 0; r' = A w e^-tau tau^3/6 peaks at
// tau = 3 (where r'' = A w^2 e^-3 (9/2 - 27/6) = 0) with value A w (27/6) e^-3; r''' vanishes at
// tau = 3 -+ sqrt(3) (the inflection points of r').
TEST(Reference, SmoothedStepAtKnownPoints) {
  const double A = 0.05, r0 = 0.01, t0 = 0.2, w = 30.0;
  const Reference ref(step(A, r0, t0, w));
  for (double t : {0.0, 0.1, t0}) {
    const ReferenceSample s = ref.at(t);
    EXPECT_EQ(s.r, r0) << t;
    EXPECT_EQ(s.rd, 0.0) << t;
    EXPECT_EQ(s.rdd, 0.0) << t;
    EXPECT_EQ(s.rddd, 0.0) << t;
  }
  // tau = 1: 1 - (8/3) e^-1 = 0.01898815687615385.
  EXPECT_NEAR(ref.at(t0 + 1.0 / w).r, r0 + A * 0.01898815687615385, 1e-16);
  // The peak of r': tau = 3, r' = A w * 0.22404180765538775.
  const double tp = t0 + 3.0 / w;
  const ReferenceSample peak = ref.at(tp);
  EXPECT_NEAR(peak.rd, A * w * 0.22404180765538775, 1e-14);
  EXPECT_NEAR(peak.rdd, 0.0, 1e-12 * A * w * w);
  EXPECT_LT(ref.at(tp - 1e-3).rd, peak.rd);
  EXPECT_LT(ref.at(tp + 1e-3).rd, peak.rd);
  EXPECT_NEAR(ref.at(t0 + (3.0 - std::sqrt(3.0)) / w).rddd, 0.0, 1e-12 * A * w * w * w);
  EXPECT_NEAR(ref.at(t0 + (3.0 + std::sqrt(3.0)) / w).rddd, 0.0, 1e-12 * A * w * w * w);
  // Settles at offset + amplitude (e^-50 50^3/6 ~ 4e-18).
  const ReferenceSample end = ref.at(t0 + 50.0 / w);
  EXPECT_NEAR(end.r, r0 + A, 1e-16);
  EXPECT_NEAR(end.rd, 0.0, 1e-15);
  // A negative step goes down.
  const Reference down(step(-0.02, 0.0, 0.0, 10.0));
  EXPECT_NEAR(down.at(10.0).r, -0.02, 1e-16);
  EXPECT_LT(down.at(0.3).rd, 0.0);
}

// Tier 3: random sines, derivatives against central differences at random times.
TEST(Reference, SineDerivativesMatchFiniteDifferences) {
  const auto cases = ehs::test::SeededCases::from_env(20260101, 300);
  ehs::test::Draw draw(cases.seed);
  for (int i = 0; i < cases.count; ++i) {
    SCOPED_TRACE(cases.replay(i));
    const double A = draw(-0.05, 0.05), f = draw(0.01, 10.0);
    const Reference ref(sine(A, f, draw(-kPi, kPi), draw(-0.02, 0.02)));
    const double w = 2.0 * kPi * f;
    const double scale[4] = {std::abs(A), std::abs(A) * w, std::abs(A) * w * w, std::abs(A) * w * w * w};
    expect_derivatives_match(ref, draw(0.0, 10.0), 1e-3 / w, scale, 1e-9);
  }
}

// Tier 3: random smoothed steps, at random times before, across and after the step. The filter
// is 4th order, so r is C^3 at t0 and the differences hold across it too.
TEST(Reference, SmoothedStepDerivativesMatchFiniteDifferences) {
  const auto cases = ehs::test::SeededCases::from_env(20260102, 300);
  ehs::test::Draw draw(cases.seed);
  for (int i = 0; i < cases.count; ++i) {
    SCOPED_TRACE(cases.replay(i));
    const double A = draw(-0.05, 0.05), w = draw(1.0, 200.0), t0 = draw(0.0, 1.0);
    const Reference ref(step(A, draw(-0.02, 0.02), t0, w));
    const double scale[4] = {std::abs(A), std::abs(A) * w, std::abs(A) * w * w, std::abs(A) * w * w * w};
    const double t = t0 + draw(-1.0, 12.0) / w;
    expect_derivatives_match(ref, t < 0.0 ? 0.0 : t, 1e-3 / w, scale, 1e-8);
  }
}

TEST(Reference, DefaultsAreValid) {
  EXPECT_EQ(ReferenceParams{}.validate(), "");
  EXPECT_EQ(step(0.02, 0.0, 0.0, 30.0).validate(), "");
  EXPECT_EQ(sine(0.02, 0.0, 0.0, 0.0).validate(), "");  // frequency 0 is a constant, allowed
  EXPECT_EQ(step(0.0, 0.0, 0.0, 30.0).validate(), "");  // zero amplitude is allowed
}

// One test per rule of ReferenceParams::validate: the bad value, the field and the rule.
TEST(Reference, ValidateRejectsNonFiniteAmplitude) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ehs::test::names_field_and_rule(sine(nan, 0.5, 0, 0).validate("reference."), "reference.amplitude", "must be finite"));
  EXPECT_TRUE(ehs::test::names_field_and_rule(step(kInf, 0, 0, 30).validate("reference."), "reference.amplitude", "must be finite"));
}

TEST(Reference, ValidateRejectsNonFiniteOffset) {
  EXPECT_TRUE(ehs::test::names_field_and_rule(sine(0.02, 0.5, 0, -kInf).validate("reference."), "reference.offset", "must be finite"));
  EXPECT_TRUE(ehs::test::names_field_and_rule(step(0.02, std::nan(""), 0, 30).validate("reference."), "reference.offset", "must be finite"));
}

TEST(Reference, ValidateRejectsNonFinitePhase) {
  EXPECT_TRUE(ehs::test::names_field_and_rule(sine(0.02, 0.5, std::nan(""), 0).validate("reference."), "reference.phase", "must be finite"));
}

TEST(Reference, ValidateRejectsBadFrequency) {
  EXPECT_TRUE(ehs::test::names_field_and_rule(sine(0.02, -0.5, 0, 0).validate("reference."), "reference.frequency_Hz", "must be finite and >= 0"));
  EXPECT_TRUE(ehs::test::names_field_and_rule(sine(0.02, kInf, 0, 0).validate("reference."), "reference.frequency_Hz", "must be finite and >= 0"));
  EXPECT_TRUE(ehs::test::names_field_and_rule(sine(0.02, std::nan(""), 0, 0).validate("reference."), "reference.frequency_Hz", "must be finite and >= 0"));
}

TEST(Reference, ValidateRejectsBadStepTime) {
  EXPECT_TRUE(ehs::test::names_field_and_rule(step(0.02, 0, -1e-3, 30).validate("reference."), "reference.step_time", "must be finite and >= 0"));
  EXPECT_TRUE(ehs::test::names_field_and_rule(step(0.02, 0, kInf, 30).validate("reference."), "reference.step_time", "must be finite and >= 0"));
}

TEST(Reference, ValidateRejectsBadFilterBandwidth) {
  EXPECT_TRUE(ehs::test::names_field_and_rule(step(0.02, 0, 0, 0.0).validate("reference."), "reference.filter_bandwidth_rad_s", "must be finite and > 0"));
  EXPECT_TRUE(ehs::test::names_field_and_rule(step(0.02, 0, 0, -30.0).validate("reference."), "reference.filter_bandwidth_rad_s", "must be finite and > 0"));
  EXPECT_TRUE(ehs::test::names_field_and_rule(step(0.02, 0, 0, std::nan("")).validate("reference."), "reference.filter_bandwidth_rad_s", "must be finite and > 0"));
}

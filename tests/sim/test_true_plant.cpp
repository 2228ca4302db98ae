// SPDX-License-Identifier: BSD-3-Clause
// sim::TruePlant and its parts: friction (33) as corrected in docs/paper-deviations.md item 3, load profiles,
// uncertainty, the plant derivative (5)-(6) and the true normal form (7)-(9) with z4 = d.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include "ehs/model/normal_form.hpp"
#include "ehs/sim/true_plant.hpp"
#include "support/test_support.hpp"

using ehs::model::Coefficients;
using ehs::model::derive_coefficients;
using ehs::model::PlantParams;
using namespace ehs::sim;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
const double kNaN = std::numeric_limits<double>::quiet_NaN();

FrictionParams no_friction() {
  FrictionParams f;
  f.fv_Ns_per_m = 0.0;
  f.fc_N = 0.0;
  f.fs_N = 0.0;
  return f;
}

LoadParams constant_load(double F) {
  LoadParams l;
  l.kind = LoadKind::Constant;
  l.value_N = F;
  return l;
}

// The docs/paper-deviations.md item 5 pattern: m +20 %, k -20 %, b -20 %, beta_e -20 %, Vt +20 %, Cd -20 %, w -20 %.
Uncertainty notes_pattern() { return paper_uncertainty_pattern(); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// Friction (33): F(v) = fv v + tanh(s v) [fc + (fs - fc) exp(-(v/cs)^2)], paper values
// fv = 121.5, fc = 51.3, fs = 621.4, cs = 0.07, s = 1.

// Tier 1, by hand:
//   F(cs)  = 121.5 0.07 + tanh(0.07) (51.3 + 570.1 e^-1)               = 26.747179028425016
//   F(1)   = 121.5 + tanh(1) (51.3 + 570.1 e^-204)                     = 160.56978020053074
//   s = 1000: F(1e-3) = 0.1215 + tanh(1) (51.3 + 570.1 e^-(1/70)^2)    = 473.28750840341235
// and at v = -cs the printed exp(-(v/cs)) would give e^{+1}; the corrected term gives -F(cs).
TEST(Friction, HandComputedValues) {
  FrictionParams f;
  EXPECT_EQ(friction_force_N(f, 0.0), 0.0);
  EXPECT_NEAR(friction_force_N(f, 0.07), 26.747179028425016, 1e-12);
  EXPECT_NEAR(friction_force_N(f, -0.07), -26.747179028425016, 1e-12);
  EXPECT_NEAR(friction_force_N(f, 1.0), 160.56978020053074, 1e-12);
  f.tanh_slope_s_per_m = 1000.0;
  EXPECT_NEAR(friction_force_N(f, 1e-3), 473.28750840341235, 1e-11);
  // Slope 0 switches the Coulomb/Stribeck part off: viscous only.
  f.tanh_slope_s_per_m = 0.0;
  EXPECT_DOUBLE_EQ(friction_force_N(f, 0.3), 121.5 * 0.3);
  // Slope at rest: fv + s fs (tanh'(0) = 1, the bracket is fs, its derivative is 0 at v = 0).
  f.tanh_slope_s_per_m = 1.0;
  EXPECT_DOUBLE_EQ(friction_slope_Ns_per_m(f, 0.0), 121.5 + 621.4);
  f.tanh_slope_s_per_m = 1000.0;
  EXPECT_DOUBLE_EQ(friction_slope_Ns_per_m(f, 0.0), 121.5 + 1000.0 * 621.4);
}

// Tier 3: F is odd and bounded by fv |v| + max(fc, fs); dF/dv matches a central difference.
TEST(Friction, OddBoundedAndSlopeMatchesFiniteDifference) {
  const auto cases = ehs::test::SeededCases::from_env(20260401, 500);
  ehs::test::Draw draw(cases.seed);
  for (int i = 0; i < cases.count; ++i) {
    SCOPED_TRACE(cases.replay(i));
    FrictionParams f;
    f.fv_Ns_per_m = draw(0.0, 500.0);
    f.fc_N = draw(0.0, 200.0);
    f.fs_N = draw(0.0, 1000.0);
    f.cs_m_per_s = draw(0.005, 0.2);
    f.tanh_slope_s_per_m = std::exp(draw(std::log(0.1), std::log(2000.0)));
    const double v = draw(-1.0, 1.0);
    const double F = friction_force_N(f, v);
    EXPECT_EQ(friction_force_N(f, -v), -F);
    EXPECT_LE(std::abs(F), f.fv_Ns_per_m * std::abs(v) + std::max(f.fc_N, f.fs_N) + 1e-12);
    EXPECT_GE(F * v, 0.0);  // dissipative: it opposes the motion
    const double h = 1e-3 * std::min(f.cs_m_per_s, 1.0 / f.tanh_slope_s_per_m);
    const double fd = ehs::test::central_difference([&](double x) { return friction_force_N(f, x); }, v, h);
    const double scale = f.fv_Ns_per_m + f.tanh_slope_s_per_m * f.fs_N + 2.0 * f.fs_N / f.cs_m_per_s;
    EXPECT_NEAR(friction_slope_Ns_per_m(f, v), fd, 1e-8 * scale) << "v = " << v;
  }
}

TEST(Friction, DefaultsArePaperValuesAndValid) {
  const FrictionParams f;
  EXPECT_EQ(f.fv_Ns_per_m, 121.5);
  EXPECT_EQ(f.fc_N, 51.3);
  EXPECT_EQ(f.fs_N, 621.4);
  EXPECT_EQ(f.cs_m_per_s, 0.07);
  EXPECT_EQ(f.tanh_slope_s_per_m, 1.0);
  EXPECT_EQ(f.validate(), "");
  EXPECT_EQ(no_friction().validate(), "");
}

// One test per rule of FrictionParams::validate.
TEST(Friction, ValidateRejectsBadFv) {
  for (double bad : {-1.0, kNaN, kInf}) {
    FrictionParams f;
    f.fv_Ns_per_m = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(f.validate("friction."), "friction.fv", "must be finite and >= 0")) << bad;
  }
}
TEST(Friction, ValidateRejectsBadFc) {
  for (double bad : {-1.0, kNaN, kInf}) {
    FrictionParams f;
    f.fc_N = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(f.validate("friction."), "friction.fc", "must be finite and >= 0")) << bad;
  }
}
TEST(Friction, ValidateRejectsBadFs) {
  for (double bad : {-1.0, kNaN, kInf}) {
    FrictionParams f;
    f.fs_N = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(f.validate("friction."), "friction.fs", "must be finite and >= 0")) << bad;
  }
}
TEST(Friction, ValidateRejectsBadCs) {
  for (double bad : {0.0, -0.07, kNaN, kInf}) {
    FrictionParams f;
    f.cs_m_per_s = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(f.validate("friction."), "friction.cs", "must be finite and > 0")) << bad;
  }
}
TEST(Friction, ValidateRejectsBadTanhSlope) {
  for (double bad : {-1.0, kNaN, kInf}) {
    FrictionParams f;
    f.tanh_slope_s_per_m = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(f.validate("friction."), "friction.tanh_slope", "must be finite and >= 0")) << bad;
  }
}

// ---------------------------------------------------------------------------------------------
// Load profiles.

TEST(Load, ProfilesByHand) {
  const LoadParams c = constant_load(1000.0);
  EXPECT_EQ(load_force_N(c, 0.0), 1000.0);
  EXPECT_EQ(load_force_N(c, 3.3), 1000.0);
  EXPECT_EQ(load_force_rate_N_per_s(c, 1.0), 0.0);

  LoadParams s;
  s.kind = LoadKind::Step;
  s.value_N = 300.0;
  s.step_time_s = 0.5;
  EXPECT_EQ(load_force_N(s, 0.0), 0.0);
  EXPECT_EQ(load_force_N(s, 0.499), 0.0);
  EXPECT_EQ(load_force_N(s, 0.5), 300.0);  // on from the step time
  EXPECT_EQ(load_force_N(s, 2.0), 300.0);
  EXPECT_EQ(load_force_rate_N_per_s(s, 0.2), 0.0);
  EXPECT_EQ(load_force_rate_N_per_s(s, 0.7), 0.0);

  LoadParams w;
  w.kind = LoadKind::Sine;
  w.value_N = 100.0;
  w.amplitude_N = 50.0;
  w.frequency_Hz = 2.0;
  EXPECT_DOUBLE_EQ(load_force_N(w, 0.0), 100.0);
  EXPECT_DOUBLE_EQ(load_force_N(w, 0.125), 150.0);  // 2 pi 2 t = pi/2
  EXPECT_DOUBLE_EQ(load_force_N(w, 0.375), 50.0);
  EXPECT_DOUBLE_EQ(load_force_rate_N_per_s(w, 0.0), 50.0 * 4.0 * std::numbers::pi);
  EXPECT_NEAR(load_force_rate_N_per_s(w, 0.125), 0.0, 1e-12);
}

TEST(Load, SineRateMatchesFiniteDifference) {
  const auto cases = ehs::test::SeededCases::from_env(20260402, 200);
  ehs::test::Draw draw(cases.seed);
  for (int i = 0; i < cases.count; ++i) {
    SCOPED_TRACE(cases.replay(i));
    LoadParams w;
    w.kind = LoadKind::Sine;
    w.value_N = draw(-2000.0, 2000.0);
    w.amplitude_N = draw(-1000.0, 1000.0);
    w.frequency_Hz = draw(0.0, 20.0);
    const double t = draw(0.0, 5.0);
    const double fd = ehs::test::central_difference([&](double x) { return load_force_N(w, x); }, t, 1e-5);
    const double scale = std::abs(w.amplitude_N) * 2.0 * std::numbers::pi * w.frequency_Hz;
    EXPECT_NEAR(load_force_rate_N_per_s(w, t), fd, 1e-7 * scale + 1e-9);
  }
}

// One test per rule of LoadParams::validate.
TEST(Load, ValidateRejectsNonFiniteValue) {
  LoadParams l;
  l.value_N = kNaN;
  EXPECT_TRUE(ehs::test::names_field_and_rule(l.validate("load."), "load.value_N", "must be finite"));
}
TEST(Load, ValidateRejectsBadStepTime) {
  for (double bad : {-0.1, kNaN, kInf}) {
    LoadParams l;
    l.step_time_s = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(l.validate("load."), "load.step_time", "must be finite and >= 0")) << bad;
  }
}
TEST(Load, ValidateRejectsNonFiniteAmplitude) {
  LoadParams l;
  l.amplitude_N = -kInf;
  EXPECT_TRUE(ehs::test::names_field_and_rule(l.validate("load."), "load.amplitude_N", "must be finite"));
}
TEST(Load, ValidateRejectsBadFrequency) {
  for (double bad : {-1.0, kNaN, kInf}) {
    LoadParams l;
    l.frequency_Hz = bad;
    EXPECT_TRUE(ehs::test::names_field_and_rule(l.validate("load."), "load.frequency_Hz", "must be finite and >= 0")) << bad;
  }
}

// ---------------------------------------------------------------------------------------------
// Uncertainty: true = nominal (1 + rel), per field.

TEST(Uncertainty, ApplyNotesPattern) {
  const PlantParams n;
  const PlantParams t = notes_pattern().apply(n);
  EXPECT_DOUBLE_EQ(t.m_kg, 12.0);
  EXPECT_DOUBLE_EQ(t.k_N_per_m, 4000.0);
  EXPECT_DOUBLE_EQ(t.b_Ns_per_m, 800.0);
  EXPECT_DOUBLE_EQ(t.beta_e_Pa, 1.44e9);
  EXPECT_DOUBLE_EQ(t.Vt_m3, 7.44e-5);
  EXPECT_DOUBLE_EQ(t.Cd, 0.48);
  EXPECT_DOUBLE_EQ(t.w_m, 4.16e-3);
  EXPECT_EQ(t.Ap_m2, n.Ap_m2);
  EXPECT_EQ(t.Cil_m5_per_Ns, n.Cil_m5_per_Ns);
  EXPECT_EQ(t.Cel_m5_per_Ns, n.Cel_m5_per_Ns);
  EXPECT_EQ(t.rho_kg_per_m3, n.rho_kg_per_m3);
  EXPECT_EQ(t.kv_m_per_mA, n.kv_m_per_mA);
  EXPECT_EQ(t.Ps_Pa, n.Ps_Pa);
  EXPECT_EQ(t.validate(), "");
}

// The plant's described fields, by name, in description order (what uncertainty.* walks).
std::vector<std::pair<std::string, double*>> numbers_of(PlantParams& p) {
  std::vector<std::pair<std::string, double*>> v;
  ehs::param::for_each_number(p, [&](const ehs::param::Info& i, double& x) { v.emplace_back(std::string(i.name), &x); });
  return v;
}

// Every field is reached: a deviation on one field changes that field only.
TEST(Uncertainty, ApplyTouchesEachFieldAlone) {
  const PlantParams n;
  PlantParams probe;
  const std::size_t count = numbers_of(probe).size();
  EXPECT_EQ(count, 14u);
  for (std::size_t f = 0; f < count; ++f) {
    Uncertainty u;
    EXPECT_EQ(u.validate(), "");
    const auto rel = numbers_of(u.rel);
    SCOPED_TRACE(rel[f].first);
    *rel[f].second = 0.5;
    PlantParams t = u.apply(n);
    PlantParams nn = n;
    const auto tv = numbers_of(t), nv = numbers_of(nn);
    for (std::size_t g = 0; g < count; ++g) {
      if (g == f) {
        EXPECT_DOUBLE_EQ(*tv[g].second, 1.5 * *nv[g].second);
      } else {
        EXPECT_EQ(*tv[g].second, *nv[g].second) << tv[g].first;
      }
    }
  }
}

// The rule of Uncertainty::validate, for each field.
TEST(Uncertainty, ValidateRejectsDeviationAtOrBelowMinusOneOrNonFinite) {
  PlantParams probe;
  const std::size_t count = numbers_of(probe).size();
  for (std::size_t f = 0; f < count; ++f) {
    for (double bad : {-1.0, -1.5, kNaN, kInf}) {
      Uncertainty u;
      const auto rel = numbers_of(u.rel);
      *rel[f].second = bad;
      EXPECT_TRUE(ehs::test::names_field_and_rule(u.validate("uncertainty."), "uncertainty." + rel[f].first,
                                                  "must be finite and > -1"))
          << bad;
    }
    Uncertainty ok;
    const auto rel = numbers_of(ok.rel);
    *rel[f].second = -0.999;
    EXPECT_EQ(ok.validate(), "") << rel[f].first;
  }
}

// ---------------------------------------------------------------------------------------------
// The plant.

TEST(TruePlant, ConstructorRefusesInvalidParts) {
  PlantParams p;
  p.m_kg = 0.0;
  try {
    TruePlant bad(p, FrictionParams{}, LoadParams{});
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(ehs::test::names_field_and_rule(e.what(), "plant.m", "must be finite and > 0"));
  }
  FrictionParams f;
  f.cs_m_per_s = 0.0;
  EXPECT_THROW(TruePlant(PlantParams{}, f, LoadParams{}), std::invalid_argument);
  LoadParams l;
  l.value_N = kNaN;
  try {
    TruePlant bad(PlantParams{}, FrictionParams{}, l);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(ehs::test::names_field_and_rule(e.what(), "load.value", "must be finite"));
  }
}

// Tier 1: (5)-(6) by hand, nominal plant, no friction, F_L = 1000 N, x = (0.01, 0.1, 1e6):
//   dx1 = 0.1,  dx2 = -500 0.01 - 100 0.1 + 4.812e-5 1e6 - 1000/10 = -66.88,
//   dx3 = -h2 0.1 - h3 1e6 + b_u sqrt(P_s -+ 1e6) u.
TEST(TruePlant, DerivativeByHand) {
  const TruePlant plant(PlantParams{}, no_friction(), constant_load(1000.0));
  const Coefficients& c = plant.coefficients();
  const PlantState x{0.01, 0.1, 1e6};
  for (double u : {2.0, -2.0, 0.0}) {
    SCOPED_TRACE(u);
    const PlantState dx = plant.derivative(x, u, 0.0);
    EXPECT_EQ(dx[0], 0.1);
    EXPECT_NEAR(dx[1], -66.88, 1e-12);
    const double dp = -c.h2 * 0.1 - c.h3 * 1e6 + c.bu * std::sqrt(12e6 - ehs::model::sgn(u) * 1e6) * u;
    EXPECT_NEAR(dx[2], dp, 1e-6 * std::abs(c.h2 * 0.1));
  }
  // Friction adds -F_F(x2)/m; the default friction at 0.1 m/s, by the formula of (33).
  const TruePlant rough(PlantParams{}, FrictionParams{}, constant_load(1000.0));
  EXPECT_NEAR(rough.derivative(x, 0.0, 0.0)[1], -66.88 - friction_force_N(FrictionParams{}, 0.1) / 10.0, 1e-12);
  // Beyond P_s the valve passes no flow in the direction of u (the root is taken as 0).
  const PlantState over{0.0, 0.0, 13e6};
  EXPECT_NEAR(plant.derivative(over, 5.0, 0.0)[2], -c.h3 * 13e6, 1e-6);
}

// The true normal form with the nominal plant, no friction and no load. Derivation:
//   z3 = dx2 = -a1 x1 - a2 x2 + a3 x3 (d2 = 0),
//   dz3/dt = -a1 x2 - a2 dx2 + a3 dx3 = -a1 z2 - a2 z3 + a3 (-h2 z2 - h3 x3 + b_u sqrt(P_s - sgn(u) x3) u)
// and a3 x3 = a1 z1 + a2 z2 + z3, so
//   dz3/dt = -a1 h3 z1 - (a1 + a2 h3 + a3 h2) z2 - (a2 + h3) z3 + a3 b_u sqrt(P_s - sgn(u) P_L) u
//          = alpha(z) + beta(z, u) u:
// the lumped disturbance z4 = d vanishes exactly; numerically it is rounding of the terms.
TEST(TruePlant, NormalFormOfNominalPlantHasNoDisturbance) {
  const auto cases = ehs::test::SeededCases::from_env(20260403, 500);
  ehs::test::Draw draw(cases.seed);
  const TruePlant plant(PlantParams{}, no_friction(), constant_load(0.0));
  const Coefficients& c = plant.coefficients();
  for (int i = 0; i < cases.count; ++i) {
    SCOPED_TRACE(cases.replay(i));
    const PlantState x{draw(-0.04, 0.04), draw(-0.3, 0.3), draw(-0.9, 0.9) * c.Ps};
    const double u = i % 10 == 0 ? 0.0 : draw(-50.0, 50.0);
    const double t = draw(0.0, 4.0);
    const auto z = plant.normal_form(x, u, t, c);
    const PlantState dx = plant.derivative(x, u, t);
    EXPECT_EQ(z[0], x[0]);
    EXPECT_EQ(z[1], x[1]);
    EXPECT_EQ(z[2], dx[1]);  // z3 is the true acceleration
    const double scale = c.a3 * c.h2 * std::abs(x[1]) + c.a3 * c.h3 * std::abs(x[2]) + c.a3 * std::abs(dx[2]) +
                         c.a1 * std::abs(x[1]) + c.a2 * std::abs(dx[1]);
    EXPECT_NEAR(z[3], 0.0, 1e-13 * scale) << "scale " << scale;
  }
}

// With a constant load F_L the same derivation gives a3 x3 = a1 z1 + a2 z2 + z3 + F_L/m, so
//   d = -h3 F_L / m + a3 b_u u [sqrt(P_s - sgn(u) x3) - sqrt(P_s - sgn(u) (x3 - F_L/A_p))]:
// the leakage term of the load, and beta evaluated at the load pressure the nominal model infers
// from z, which is off by F_L/A_p. For u = 0 and F_L = 1000 N: d = -100 h3 = -385.66 m/s^3.
TEST(TruePlant, NormalFormWithConstantLoad) {
  const double FL = 1000.0;
  const TruePlant plant(PlantParams{}, no_friction(), constant_load(FL));
  const Coefficients& c = plant.coefficients();
  const PlantState x0{0.005, -0.02, 2e6};
  EXPECT_NEAR(plant.normal_form(x0, 0.0, 0.0, c)[3], -100.0 * c.h3, 1e-9);
  EXPECT_NEAR(plant.normal_form(x0, 0.0, 0.0, c)[3], -385.66, 0.01);
  const auto cases = ehs::test::SeededCases::from_env(20260404, 500);
  ehs::test::Draw draw(cases.seed);
  for (int i = 0; i < cases.count; ++i) {
    SCOPED_TRACE(cases.replay(i));
    // |x3| <= 0.7 P_s keeps P_s -+ (x3 - F_L/A_p) above beta's floor of 0.01 P_s.
    const PlantState x{draw(-0.04, 0.04), draw(-0.3, 0.3), draw(-0.7, 0.7) * c.Ps};
    const double u = draw(-50.0, 50.0);
    const double s = ehs::model::sgn(u);
    const auto z = plant.normal_form(x, u, draw(0.0, 4.0), c);
    EXPECT_DOUBLE_EQ(z[2], plant.derivative(x, u, 0.0)[1]);
    const double d = -c.h3 * FL * c.inv_m +
                     c.a3 * c.bu * u * (std::sqrt(c.Ps - s * x[2]) - std::sqrt(c.Ps - s * (x[2] - FL / 4.812e-4)));
    const double scale = c.a3 * c.h2 * std::abs(x[1]) + c.a3 * c.bu * std::abs(u) * std::sqrt(2.0 * c.Ps);
    EXPECT_NEAR(z[3], d, 1e-12 * scale);
  }
}

// Tier 3, the general case: uncertain plant, friction with a random tanh slope, a sinusoidal
// load. z4 = d must equal dz3/dt - alpha(z) - beta(z, u) u with dz3/dt the rate of the true
// acceleration along the motion (u held), here a central difference of acc(x + tau dx/dt, t + tau)
// in tau. This checks the analytic jerk (friction slope, load rate) of normal_form().
TEST(TruePlant, NormalFormDisturbanceMatchesFiniteDifferenceOfAcceleration) {
  const auto cases = ehs::test::SeededCases::from_env(20260405, 500);
  ehs::test::Draw draw(cases.seed);
  const Coefficients n = derive_coefficients(PlantParams{});
  int skipped = 0;
  for (int i = 0; i < cases.count; ++i) {
    SCOPED_TRACE(cases.replay(i));
    Uncertainty unc;
    for (auto& [name, x] : numbers_of(unc.rel)) {
      if (name != "area_ratio") *x = draw(-0.2, 0.2);  // a geometry in (0, 1]: a double rod here
    }
    FrictionParams fr;
    fr.tanh_slope_s_per_m = std::exp(draw(0.0, std::log(1000.0)));
    LoadParams ld;
    ld.kind = LoadKind::Sine;
    ld.value_N = draw(-2000.0, 2000.0);
    ld.amplitude_N = draw(-1000.0, 1000.0);
    ld.frequency_Hz = draw(0.0, 10.0);
    const TruePlant plant(unc.apply(PlantParams{}), fr, ld);
    const double Ps = plant.coefficients().Ps;
    const PlantState x{draw(-0.04, 0.04), draw(-0.3, 0.3), draw(-0.8, 0.8) * Ps};
    const double u = draw(-40.0, 40.0), t = draw(0.0, 4.0);
    const PlantState dx = plant.derivative(x, u, t);
    auto acc = [&](double tau) {
      return plant.derivative({x[0] + tau * dx[0], x[1] + tau * dx[1], x[2] + tau * dx[2]}, u, t + tau)[1];
    };
    const double jerk = ehs::test::central_difference(acc, 0.0, 1e-8);
    const auto z = plant.normal_form(x, u, t, n);
    ASSERT_EQ(z[2], dx[1]);
    // Skip states where the nominal beta sits on its floor (the load pressure the nominal model
    // infers from the true z is beyond P_s): there d is defined by the floored beta.
    if (n.Ps - ehs::model::sgn(u) * ehs::model::load_pressure_from_z(n, z[0], z[1], z[2]) <=
        ehs::model::kMinValveDrop * n.Ps) {
      ++skipped;
      continue;
    }
    const double d = jerk - ehs::model::alpha(n, z[0], z[1], z[2]) -
                     ehs::model::beta(n, z[0], z[1], z[2], ehs::model::sgn(u)) * u;
    const double scale = plant.coefficients().a3 * std::abs(dx[2]) + 600.0 * std::abs(x[1]) +
                         100.0 * std::abs(dx[1]) * (1.0 + std::abs(friction_slope_Ns_per_m(fr, x[1])) / 10.0) +
                         std::abs(load_force_rate_N_per_s(ld, t));
    EXPECT_NEAR(z[3], d, 1e-7 * scale) << "scale " << scale;
  }
  EXPECT_LT(skipped, cases.count / 5);
}

// SPDX-License-Identifier: BSD-3-Clause
// The two-chamber plant (sim/two_chamber.hpp): the paper's (6) as its limit at the level of the
// right-hand side, mass conservation along a run, the end stops, the cavitation floor, the
// fluid's bulk modulus with air, and the settings' rules.
#include <gtest/gtest.h>

#include <boost/numeric/odeint.hpp>
#include <cmath>
#include <numbers>

#include "ehs/model/normal_form.hpp"
#include "ehs/sim/sampled_loop.hpp"
#include "ehs/sim/two_chamber.hpp"
#include "ehs/sim/true_plant.hpp"

namespace ehs::sim {
namespace {

/// The settings under which (6) is the two-chamber plant's limit (two_chamber.hpp header).
TruePlantSettings paper_limit() {
  TruePlantSettings s;
  s.model = PlantModel::TwoChamber;
  s.cylinder.volumes = ChamberVolumes::MidStroke;
  // The stops at the default +-43 mm: far from every state below.
  return s;
}

TEST(TwoChamber, RightHandSideIsThePapersSixInTheLimit) {
  const model::PlantParams p;
  const FrictionParams f;
  const LoadParams l;
  const TruePlant six(p, f, l);
  const TwoChamberPlant two(p, f, l, paper_limit());
  for (double PL : {-6e6, -1e6, 0.0, 2.5e6, 8e6}) {
    for (double u : {-40.0, -3.0, 0.0, 5.0, 45.0}) {
      const double x = 0.013, v = -0.07;
      const ChamberState c = two.at_rest(x, v, PL);
      EXPECT_NEAR(c[2] + c[3], p.Ps_Pa, 1e-9 * p.Ps_Pa);
      EXPECT_NEAR(two.load_pressure_Pa(c), PL, 1e-9 * p.Ps_Pa);
      const ChamberState d2 = two.derivative<false>(c, u, 0.3);
      const PlantState d6 = six.derivative({x, v, PL}, u, 0.3);
      EXPECT_DOUBLE_EQ(d2[0], d6[0]);
      EXPECT_NEAR(d2[1], d6[1], 1e-12 * (std::abs(d6[1]) + 1.0)) << "PL " << PL << " u " << u;
      const double dPL = d2[2] - d2[3];
      EXPECT_NEAR(dPL, d6[2], 1e-10 * (std::abs(d6[2]) + 1e3)) << "PL " << PL << " u " << u;
      // The sum p_A + p_B is invariant at P_s (all leakage internal, symmetric valve).
      EXPECT_NEAR(d2[2] + d2[3], 0.0, 1e-10 * (std::abs(d2[2]) + 1e3));
    }
  }
}

TEST(TwoChamber, SingleRodLoadPressureModelMatchesTheChambersAtRest) {
  // The single-rod load-pressure model of (6) (plant.area_ratio < 1; model::valve_drop_Pa and the
  // gain factor sqrt(2 / (1 + alpha^3))) against the two-chamber plant at the pressures of a
  // steady motion: the valve term of dP_L/dt agrees (docs/fidelity.md, "Single rod").
  model::PlantParams p;
  p.area_ratio = 0.6;
  TruePlantSettings s = paper_limit();
  const TwoChamberPlant two(p, {}, {}, s);
  const TruePlant six(p, {}, {});
  const model::Coefficients c6 = model::derive_coefficients(p);
  for (double PL : {-2e6, 0.0, 3e6}) {
    for (double u : {-20.0, 20.0}) {
      // Chamber pressures of a steady motion in the direction of u.
      const double a = p.area_ratio, a3 = a * a * a, Ps = p.Ps_Pa;
      ChamberState x;
      if (u > 0) {
        const double pA = (PL + a3 * Ps) / (1 + a3);
        x = {0.0, 0.0, pA, a * a * (Ps - pA)};
      } else {
        const double pB = (Ps - a * a * PL) / (1 + a3);
        x = {0.0, 0.0, PL + a * pB, pB};
      }
      ASSERT_NEAR(two.load_pressure_Pa(x), PL, 1e-6);
      // The valve flow into A, scaled as (6)'s valve term: dP_L/dt's valve part = (4 beta / V_t) Q_A
      // at mid-stroke with the equivalent volume (frozen volumes, no leakage, v = 0).
      ChamberFlows fl;
      (void)two.derivative<false>(x, u, 0.0, &fl);
      const double six_valve = c6.bu * std::sqrt(model::valve_drop_Pa(c6, model::sgn(u), PL)) * u;
      const double two_valve = 4.0 * p.beta_e_Pa / p.Vt_m3 * fl.Q_A;
      EXPECT_NEAR(two_valve, six_valve, 1e-9 * std::abs(six_valve)) << "PL " << PL << " u " << u;
      // The flows agree with the steady split: Q_B = -alpha Q_A.
      EXPECT_NEAR(fl.Q_B, -a * fl.Q_A, 1e-9 * std::abs(fl.Q_A));
      (void)six;
    }
  }
}

TEST(TwoChamber, MassIsConservedAlongARun) {
  // Constant bulk modulus (no air, rigid walls): the oil mass in a chamber is rho0 exp(p/beta) V.
  // Its rate must equal rho0 exp(p/beta) times the net inflow (valve flow minus leakage and relief)
  // that the right-hand side reports. Integrated side by side, to 1e-9 of the mass.
  model::PlantParams p;
  p.area_ratio = 0.55;
  p.m_kg = 40.0;
  TruePlantSettings s;
  s.model = PlantModel::TwoChamber;
  s.cylinder.hose_volume_A_m3 = 2e-5;
  s.cylinder.external_leakage_share = 0.5;
  s.valve.lap_PA = -0.01;  // port A underlapped, port B overlapped: asymmetric, but no chamber drains at null
  s.valve.lap_AT = -0.01;
  s.valve.lap_PB = 0.02;
  s.valve.lap_BT = 0.02;
  s.valve.null_leakage_m3_per_s = 1e-6;
  s.valve.transition_Pa = 2e4;
  const TwoChamberPlant plant(p, FrictionParams{}, LoadParams{}, s);
  const double beta = p.beta_e_Pa;
  using S = std::array<double, 6>;  // x, v, pA, pB, inflow integral A, B (scaled by rho0 = 1)
  auto rhs = [&](const S& q, S& dq, double t) {
    const double u = 6.0 * std::sin(2.0 * std::numbers::pi * 2.0 * t);
    ChamberFlows f;
    const ChamberState d = plant.derivative<false>({q[0], q[1], q[2], q[3]}, u, t, &f);
    for (int i = 0; i < 4; ++i) dq[i] = d[i];
    dq[4] = std::exp(q[2] / beta) * (f.Q_A - f.leak_A);
    dq[5] = std::exp(q[3] / beta) * (f.Q_B - f.leak_B);
  };
  auto mass = [&](const S& q) {
    ChamberFlows f;
    (void)plant.derivative<false>({q[0], q[1], q[2], q[3]}, 0.0, 0.0, &f);
    return std::array<double, 2>{std::exp(q[2] / beta) * f.V_A, std::exp(q[3] / beta) * f.V_B};
  };
  const ChamberState c0 = plant.at_rest(0.0, 0.0, 0.0);
  S q{c0[0], c0[1], c0[2], c0[3], 0.0, 0.0};
  const auto m0 = mass(q);
  namespace odeint = boost::numeric::odeint;
  auto stepper = odeint::make_dense_output(1e-13, 1e-13, odeint::runge_kutta_dopri5<S>());
  stepper.initialize(q, 0.0, 1e-7);
  double worst = 0.0, min_p = 1e300, max_abs_x = 0.0;
  for (int k = 1; k <= 1000; ++k) {
    const double t = 1e-3 * k;
    while (stepper.current_time() < t) stepper.do_step(rhs);
    S x;
    stepper.calc_state(t, x);
    const auto m = mass(x);
    worst = std::max({worst, std::abs(m[0] - m0[0] - x[4]) / m0[0], std::abs(m[1] - m0[1] - x[5]) / m0[1]});
    min_p = std::min({min_p, x[2], x[3]});
    max_abs_x = std::max(max_abs_x, std::abs(x[0]));
  }
  EXPECT_LE(worst, 1e-9);
  // The run is what the test means: no cavitation, no stop contact, a real motion.
  EXPECT_GT(min_p, s.fluid.cavitation_Pa + detail::kCavitationWidth_Pa);
  EXPECT_LT(max_abs_x, plant.half_stroke_m());
  EXPECT_GT(max_abs_x, 1e-4);
}

TEST(TwoChamber, MassBalanceDetectsAWrongContinuityEquation) {
  // The check above fails for a plant whose volume ignores the rod (A_B taken as A_A): the same
  // integral with the true areas against a right-hand side built for area_ratio 1.
  model::PlantParams p1, p2;
  p2.area_ratio = 0.55;
  TruePlantSettings s;
  s.model = PlantModel::TwoChamber;
  const TwoChamberPlant wrong(p1, {}, {}, s), right(p2, {}, {}, s);
  ChamberFlows fw, fr;
  const ChamberState x{0.01, 0.05, 6e6, 4e6};
  (void)wrong.derivative<false>(x, 3.0, 0.0, &fw);
  (void)right.derivative<false>(x, 3.0, 0.0, &fr);
  EXPECT_GT(std::abs(fw.V_B - fr.V_B) / fr.V_B, 1e-3);
}

TEST(TwoChamber, EndStopOnlyPushes) {
  const model::PlantParams p;
  TruePlantSettings s;
  s.model = PlantModel::TwoChamber;
  const TwoChamberPlant plant(p, {}, {}, s);
  const double L2 = plant.half_stroke_m();
  ChamberFlows f;
  for (double dx : {-1e-4, 0.0, 1e-6, 1e-4}) {
    for (double v : {-0.5, 0.0, 0.5}) {
      (void)plant.derivative<false>({L2 + dx, v, 6e6, 6e6}, 0.0, 0.0, &f);
      EXPECT_LE(f.F_stop, 0.0) << dx << " " << v;  // at the + stop: pushes towards -x or not at all
      if (dx <= 0.0) EXPECT_EQ(f.F_stop, 0.0);
      (void)plant.derivative<false>({-L2 - dx, v, 6e6, 6e6}, 0.0, 0.0, &f);
      EXPECT_GE(f.F_stop, 0.0) << dx << " " << v;
    }
  }
  // Leaving the stop fast: the damper would pull; the contact does not.
  (void)plant.derivative<false>({L2 + 1e-6, -0.5, 6e6, 6e6}, 0.0, 0.0, &f);
  EXPECT_EQ(f.F_stop, 0.0);
}

TEST(TwoChamber, CavitationFloorHoldsUnderHardReversals) {
  // A heavy load reversed at full current every 40 ms: the outlet chamber's pressure is pulled
  // down by the load's momentum. Every pressure stays at or above the floor, the run finishes.
  SampledLoopSpec spec;
  spec.true_params.m_kg = 400.0;
  spec.nominal = spec.true_params;
  spec.load.value_N = 0.0;
  spec.true_plant.model = PlantModel::TwoChamber;
  spec.true_plant.valve.opening_limit = 1.0;
  spec.duration_s = 0.4;
  spec.stroke_m = 0.043;
  SampledPlant plant(spec);
  const double floor = spec.true_plant.fluid.cavitation_Pa;
  double min_p = 1e300;
  bool reached = false;
  for (int k = 0; k < 400; ++k) {
    const double u = (k / 40) % 2 == 0 ? 50.0 : -50.0;
    ASSERT_TRUE(plant.advance(u, 1e-3 * (k + 1))) << plant.stop_reason();
    const ChamberState c = plant.chamber_state();
    min_p = std::min({min_p, c[2], c[3]});
    reached = reached || std::min(c[2], c[3]) < floor + 0.2e6;
    for (double v : c) ASSERT_TRUE(std::isfinite(v));
  }
  EXPECT_TRUE(reached) << "the test must drive a chamber to the floor (lowest " << min_p << " Pa)";
  EXPECT_GE(min_p, floor - 1.0);  // 1 Pa: the integration's tolerance on a state of order 1e6 Pa
}

TEST(TwoChamber, AirLowersTheBulkModulusAtLowPressure) {
  const model::PlantParams p;
  TruePlantSettings s;
  s.model = PlantModel::TwoChamber;
  s.fluid.air_fraction = 0.01;
  const TwoChamberPlant plant(p, {}, {}, s);
  EXPECT_LT(plant.fluid_bulk_modulus_Pa(0.0), 0.02 * p.beta_e_Pa);       // at 1 atm: mostly air
  EXPECT_GT(plant.fluid_bulk_modulus_Pa(10e6), 0.5 * p.beta_e_Pa);       // compressed away at 100 bar
  EXPECT_LT(plant.fluid_bulk_modulus_Pa(10e6), p.beta_e_Pa);
  s.fluid.air_fraction = 0.0;
  const TwoChamberPlant none(p, {}, {}, s);
  EXPECT_EQ(none.fluid_bulk_modulus_Pa(0.0), p.beta_e_Pa);
}

TEST(TwoChamber, SettingsRulesNameTheKey) {
  TruePlantSettings s;
  s.fluid.cavitation_Pa = -2e5;
  EXPECT_EQ(s.validate("true_plant.").rfind("true_plant.fluid.cavitation_Pa: must be > -true_plant.fluid.atmospheric_Pa", 0), 0u)
      << s.validate("true_plant.");
  s = {};
  s.valve.lap_PA = 0.7;
  EXPECT_EQ(s.validate("true_plant.").rfind("true_plant.valve.lap_PA: must be in [-0.5, 0.5]", 0), 0u) << s.validate("true_plant.");
  s = {};
  s.cylinder.dead_volume_A_m3 = -1e-6;
  EXPECT_EQ(s.validate("true_plant.").rfind("true_plant.cylinder.dead_volume_A_m3: must be", 0), 0u);
  // Derived dead volumes: V_t too small for the stroke.
  s = {};
  s.model = PlantModel::TwoChamber;
  s.cylinder.stroke_m = 0.5;
  const std::string e = two_chamber_problem(model::PlantParams{}, {}, {}, s);
  EXPECT_EQ(e.rfind("true_plant.cylinder.dead_volume_A_m3: derived from plant.Vt", 0), 0u) << e;
}

}  // namespace
}  // namespace ehs::sim

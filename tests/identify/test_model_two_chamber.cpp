// SPDX-License-Identifier: BSD-3-Clause
// The two-chamber model of the fit (ehs/identify/model_two_chamber.hpp; docs/identification.md):
// its right-hand side against the simulator's plant, groups <-> identified scenario, the spool's
// output, the recovery of the groups from a short synthetic log of a perturbed plant, and the
// rules (a log without a chamber pressure, a scenario without the two-chamber geometry, the
// option's value, the excitation's chamber pressures on a load-pressure plant).
#include "ehs/identify/model_two_chamber.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "ehs/identify/excitation.hpp"
#include "ehs/identify/identify.hpp"
#include "ehs/scenario/scenario.hpp"
#include "support/test_support.hpp"

namespace {

using namespace ehs;
using TC = identify::ModelTwoChamber;

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_UNDEFINED__)
constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(undefined_behavior_sanitizer)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif
#else
constexpr bool kSanitized = false;
#endif

// The single-rod axis as shipped, or without air and with rigid hoses.
scenario::Scenario single_rod(bool air = false) {
  scenario::Scenario s =
      scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/axes/single_rod_1khz.toml");
  if (!air) {
    s.true_plant.fluid.air_fraction = 0.0;
    s.true_plant.fluid.beta_hose_Pa = std::numeric_limits<double>::infinity();
  }
  return s;
}

std::string identify_error(const std::function<void()>& f) {
  return test::thrown_message<identify::IdentifyError>(f);
}

TEST(IdentifyTwoChamber, RightHandSideIsTheSimulatorsPlant) {
  const scenario::Scenario s = single_rod(true);  // with air and hoses
  const auto g = TC::groups_of(s.plant, s.true_plant, s.friction, s.load.value_N);
  const TC::Known k = TC::known_of(s);
  const sim::TwoChamberPlant plant(s.plant, s.friction, s.load, s.true_plant);
  for (const auto& [x, i] : std::initializer_list<std::pair<sim::ChamberState, double>>{
           {{0.0, 0.0, 4e6, 5e6}, 3.0}, {{0.012, -0.05, 7e6, 2e6}, -8.0}, {{-0.03, 0.1, 1e6, 9e6}, 35.0}}) {
    const sim::ChamberState want = plant.derivative<false>(x, i, 0.0);
    double got[4];
    TC::rhs(k, g.data(), x.data(), i, got);
    for (int j = 0; j < 4; ++j) EXPECT_NEAR(got[j], want[j], 1e-9 * (std::abs(want[j]) + 1e-3)) << j;
  }
}

TEST(IdentifyTwoChamber, IdentifiedScenarioHasTheGroups) {
  const scenario::Scenario s = single_rod(true);
  auto g = TC::groups_of(s.plant, s.true_plant, s.friction, s.load.value_N);
  g[TC::A2] *= 1.2;
  g[TC::A3] *= 0.9;
  g[TC::CA] *= 1.1;
  g[TC::CB] *= 0.85;
  g[TC::KQ] *= 1.15;
  g[TC::CI] *= 0.7;
  g[TC::FL] = 250.0;
  const scenario::Scenario id = TC::scenario_of(g, s);
  EXPECT_EQ(id.validate(), "");
  EXPECT_EQ(id.true_plant.model, sim::PlantModel::TwoChamber);
  const auto back = TC::groups_of(id.plant, id.true_plant, id.friction, id.load.value_N);
  for (std::size_t j = 0; j < TC::kGroups; ++j) EXPECT_NEAR(back[j], g[j], 1e-9 * std::abs(g[j]) + 1e-12) << j;
  // The null leakage of the valve is kept whatever K.
  EXPECT_EQ(TC::known_of(id).null_flow_coefficient, TC::known_of(s).null_flow_coefficient);
  // It loads back from its own TOML.
  const scenario::Scenario again = scenario::parse_scenario(scenario::to_toml(id), "identified");
  EXPECT_EQ(scenario::to_toml(again), scenario::to_toml(id));
}

TEST(IdentifyTwoChamber, SpoolOutputIsTheStepResponse) {
  identify::AxisLog log;
  for (int k = 0; k <= 20; ++k) {
    log.t_s.push_back(1e-3 * k);
    log.current_mA.push_back(10.0);
  }
  sim::SpoolParams sp;
  sp.order = 1;
  sp.bandwidth_Hz = 100.0;
  const auto i = identify::spool_current_mA(log, sp);
  const double w = 2.0 * std::numbers::pi * 100.0;
  for (int k = 0; k <= 20; ++k) {
    const double want = 10.0 * (1.0 - std::exp(-w * 1e-3 * k));  // the step response at the row
    EXPECT_NEAR(i[static_cast<std::size_t>(k)], want, 1e-5) << k;  // RK4 at w h = 0.09
  }
  std::vector<double> rate;
  (void)identify::spool_current_mA(log, sp, &rate);
  EXPECT_TRUE(rate.empty());  // order 1: its rate jumps at the rows, none given
  // Order 2 (damping 0.7): the step response and its rate at the rows, in closed form.
  sp.order = 2;
  const auto i2 = identify::spool_current_mA(log, sp, &rate);
  ASSERT_EQ(rate.size(), log.size());
  const double z = sp.damping, wd = w * std::sqrt(1.0 - z * z);
  for (std::size_t k = 0; k <= 20; ++k) {
    const double t = 1e-3 * static_cast<double>(k), e = std::exp(-z * w * t);
    EXPECT_NEAR(i2[k], 10.0 * (1.0 - e * (std::cos(wd * t) + z / std::sqrt(1.0 - z * z) * std::sin(wd * t))), 1e-5)
        << k;
    EXPECT_NEAR(rate[k], 10.0 * w / std::sqrt(1.0 - z * z) * e * std::sin(wd * t), 1e-2) << k;
  }
  sp.order = 0;
  EXPECT_EQ(identify::spool_current_mA(log, sp, &rate), log.current_mA);
  EXPECT_TRUE(rate.empty());
}

TEST(IdentifyTwoChamber, ShortLogOfAPerturbedPlantGivesItsGroups) {
  if (kSanitized) GTEST_SKIP() << "slow under sanitizers";
  const scenario::Scenario s = single_rod(true);
  // The true plant: mass, damping, oil, leakage and the valve's rated flow off the nominal.
  scenario::Scenario truth = s;
  truth.uncertainty.rel.m_kg = 0.15;
  truth.uncertainty.rel.b_Ns_per_m = -0.2;
  truth.uncertainty.rel.beta_e_Pa = 0.12;
  truth.uncertainty.rel.Cil_m5_per_Ns = -0.15;
  truth.true_plant.valve.rated_flow_m3_per_s *= 1.1;
  identify::ExcitationSettings e;
  e.signal = identify::ExcitationSignal::Multisine;
  e.f_end_Hz = 30.0;
  e.duration_s = 6.0;
  e.log_chamber_pressures = true;
  const identify::ExcitationRun run = identify::run_excitation(truth, e);
  ASSERT_TRUE(run.completed) << run.message;
  const auto want = TC::groups_of(truth.uncertainty.apply(truth.plant), truth.true_plant, s.friction, 0.0);
  identify::FitOptions o;
  o.model = identify::FitModel::TwoChamber;
  o.max_relative_std_error = 10.0;  // b/m is weakly determined by a 6 s log (asserted below)
  const identify::Identification id = identify::identify_axis(run.log, s, o, "perturbed single rod");
  const auto& gr = id.fit.groups;
  EXPECT_TRUE(gr[TC::A1].fixed);
  // The hydraulic groups and the mass within 2 %; b/m is not determined by 6 s (tens of per cent
  // at 1 sigma): its interval must hold the truth.
  for (auto j : {TC::A3, TC::CA, TC::CB, TC::KQ, TC::CI}) {
    EXPECT_NEAR(gr[j].value / want[j], 1.0, 0.02) << gr[j].name << " " << gr[j].value << " vs " << want[j];
  }
  for (const auto& g : gr) std::printf("  %s = %.6g (rel. std %.3g)\n", g.name.c_str(), g.value, g.rel_std_error);
  EXPECT_LT(gr[TC::A2].ci95_lo, want[TC::A2]);
  EXPECT_GT(gr[TC::A2].ci95_hi, want[TC::A2]);
  EXPECT_LT(std::abs(gr[TC::FL].value), 20.0);
  // identified.toml simulates the identified two-chamber plant.
  const scenario::Scenario back = scenario::parse_scenario(identify::identified_toml(id, 3.0), "identified");
  EXPECT_EQ(back.true_plant.model, sim::PlantModel::TwoChamber);
  EXPECT_NEAR(back.plant.m_kg, s.plant.Ap_m2 / gr[TC::A3].value, 1e-9 * back.plant.m_kg);
  const auto j = nlohmann::json::parse(identify::fit_json(id, 3.0));
  EXPECT_EQ(j["groups"].size(), TC::kGroups);
  EXPECT_TRUE(j["residuals"].contains("chamber_pressures"));
  EXPECT_NE(identify::fit_csv(id, run.log).find("simulated_pressure_B_Pa"), std::string::npos);
}

TEST(IdentifyTwoChamber, LogWithoutAChamberPressureIsRefusedNamingTheColumn) {
  const scenario::Scenario s = single_rod();
  identify::AxisLog log;
  for (int k = 0; k < 100; ++k) {
    log.t_s.push_back(1e-3 * k);
    log.current_mA.push_back(std::sin(0.1 * k));
    log.position_m.push_back(1e-4 * std::sin(0.1 * k));
    log.pressure_A_Pa.push_back(5e6);
  }
  identify::FitOptions o;
  o.model = identify::FitModel::TwoChamber;
  std::string m = identify_error([&] { (void)identify::identify_axis(log, s, o, "x"); });
  EXPECT_NE(m.find("the log has no 'pressure_B_Pa' column"), std::string::npos) << m;
  log.pressure_A_Pa.clear();
  m = identify_error([&] { (void)identify::identify_axis(log, s, o, "x"); });
  EXPECT_NE(m.find("'pressure_A_Pa'"), std::string::npos) << m;
}

TEST(IdentifyTwoChamber, ScenarioMustGiveTheTwoChamberGeometry) {
  scenario::Scenario s = single_rod();
  s.true_plant.model = sim::PlantModel::LoadPressure;
  std::string m = identify_error([&] { (void)TC::known_of(s); });
  EXPECT_NE(m.find("needs the scenario's true_plant.model = \"two_chamber\""), std::string::npos) << m;
  s = single_rod();
  s.true_plant.cylinder.dead_volume_B_m3 = std::numeric_limits<double>::quiet_NaN();
  m = identify_error([&] { (void)TC::known_of(s); });
  EXPECT_NE(m.find("true_plant.cylinder.dead_volume_A_m3 and dead_volume_B_m3 must be given"), std::string::npos)
      << m;
}

TEST(IdentifyTwoChamber, ModelOptionOutsideItsRuleIsNamed) {
  identify::FitOptions o;
  o.model = static_cast<identify::FitModel>(7);
  EXPECT_EQ(o.validate(), "identify.model: must be one of: 6, two_chamber (got 7)");
  const scenario::Scenario s = single_rod();
  identify::AxisLog log;
  const std::string m = identify_error([&] { (void)identify::identify_axis(log, s, o, "x"); });
  EXPECT_NE(m.find("identify.model: must be one of: 6, two_chamber"), std::string::npos) << m;
}

TEST(IdentifyTwoChamber, ChamberPressuresNeedTheTwoChamberPlant) {
  scenario::Scenario s =
      scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/paper/experiment_1khz_fast.toml");
  identify::ExcitationSettings e;
  e.duration_s = 1.0;
  e.log_chamber_pressures = true;
  try {
    (void)identify::run_excitation(s, e);
    ADD_FAILURE() << "no ScenarioError";
  } catch (const scenario::ScenarioError& err) {
    EXPECT_NE(std::string(err.what()).find("excitation.log_chamber_pressures: needs true_plant.model = \"two_chamber\""),
              std::string::npos)
        << err.what();
  }
  // On the two-chamber plant the log has both columns, and they read back.
  const scenario::Scenario sr = single_rod();
  const identify::ExcitationRun run = identify::run_excitation(sr, e);
  ASSERT_EQ(run.log.pressure_A_Pa.size(), run.log.size());
  ASSERT_EQ(run.log.pressure_B_Pa.size(), run.log.size());
  const identify::AxisLog back = identify::parse_axis_log(identify::axis_log_csv(run.log), "log");
  EXPECT_EQ(back.pressure_B_Pa.size(), run.log.size());
  EXPECT_NEAR(back.pressure_A_Pa[100], run.log.pressure_A_Pa[100], 1e-3);
}

}  // namespace

// SPDX-License-Identifier: BSD-3-Clause
// Identification of model (6) from excitation logs (docs/identification.md): the groups <->
// plant mapping, the fit on simulated logs (noise-free and with the 12-bit ADC and noise), the
// refusal of bad logs (line and column named) and of logs that do not excite a group (the group
// named), the [excitation] settings, and the outputs (identified.toml loads back as a scenario
// with a [montecarlo] box; fit.json has no inf/nan).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>

#include "ehs/identify/excitation.hpp"
#include "ehs/identify/identify.hpp"
#include "ehs/identify/recovery.hpp"
#include "ehs/studies/design.hpp"
#include "ehs/scenario/scenario.hpp"
#include "support/test_support.hpp"

namespace {

using namespace ehs;
using identify::Model6;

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

scenario::Scenario fast_axis() {
  return scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/paper/experiment_1khz_fast.toml");
}

identify::ExcitationSettings short_chirp(double duration_s) {
  identify::ExcitationSettings e;
  e.duration_s = duration_s;
  return e;
}

std::string expect_identify_error(const std::function<void()>& f) {
  return test::thrown_message<identify::IdentifyError>(f);
}

TEST(IdentifyModel6, GroupsAndPlantRoundTrip) {
  const scenario::Scenario s = fast_axis();
  const model::PlantParams truth = s.uncertainty.apply(s.plant);
  const auto g = Model6::groups_of(truth, 1234.0);
  const model::PlantParams p = Model6::plant_of(g, s.plant);  // another V_t, C_d, w: same groups
  const auto g2 = Model6::groups_of(p, 1234.0);
  for (std::size_t k = 0; k < Model6::kGroups; ++k)
    EXPECT_NEAR(g2[k] / g[k], 1.0, 1e-12) << Model6::kInfo[k].name;
  EXPECT_NEAR(p.m_kg, truth.m_kg, 1e-12 * truth.m_kg);  // A_p given: the mass itself
}

// A single rod (area ratio 0.609): the groups carry the valve's sqrt(2 / (1 + alpha^3)) and come back.
TEST(IdentifyModel6, SingleRodGroupsAndPlantRoundTrip) {
  const scenario::Scenario s =
      scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/axes/single_rod_1khz.toml");
  ASSERT_LT(s.plant.area_ratio, 1.0);
  const auto g = Model6::groups_of(s.plant, 0.0);
  const model::PlantParams p = Model6::plant_of(g, s.plant);
  EXPECT_NEAR(p.kv_m_per_mA / s.plant.kv_m_per_mA, 1.0, 1e-12);
  const auto g2 = Model6::groups_of(p, 0.0);
  for (std::size_t k = 0; k < Model6::kGroups; ++k)
    if (g[k] != 0.0) EXPECT_NEAR(g2[k] / g[k], 1.0, 1e-12) << Model6::kInfo[k].name;
}

// The fit's valve drop is the controllers' (model::valve_drop_Pa), double and single rod.
TEST(IdentifyModel6, ValveDropIsTheModelsOne) {
  for (double alpha : {1.0, 0.609}) {
    model::PlantParams p;
    p.area_ratio = alpha;
    const model::Coefficients c = model::derive_coefficients(p);
    const Model6::Known k{p.Ap_m2, p.Ps_Pa, {}, alpha};
    for (double sg : {-1.0, 0.0, 1.0}) {
      for (double pl : {-3e6, 0.0, 2e6}) {
        EXPECT_DOUBLE_EQ(Model6::valve_drop(k, sg, pl), model::valve_drop_Pa(c, sg, pl)) << alpha << " " << sg;
      }
    }
  }
}

TEST(IdentifyModel6, RightHandSideIsTheTruePlants) {
  const scenario::Scenario s = fast_axis();
  const model::PlantParams truth = s.uncertainty.apply(s.plant);
  sim::TruePlant plant(truth, s.friction, s.load);
  const auto g = Model6::groups_of(truth, s.load.value_N);
  const Model6::Known k{truth.Ap_m2, truth.Ps_Pa, s.friction};
  for (const sim::PlantState x : {sim::PlantState{0.003, 0.02, 2.5e6}, sim::PlantState{-0.01, -0.05, -1e6}}) {
    for (double u : {-3.0, 0.0, 2.0}) {
      const sim::PlantState want = plant.derivative(x, u, 0.0);
      double dx[3];
      Model6::rhs(k, g.data(), x.data(), u, dx);
      for (int i = 0; i < 3; ++i) EXPECT_NEAR(dx[i], want[i], 1e-9 * (std::abs(want[i]) + 1.0)) << i;
    }
  }
}

TEST(IdentifySavitzkyGolay, CubicIsExact) {
  std::vector<double> y;
  const double dt = 1e-3;
  for (int i = 0; i < 100; ++i) {
    const double t = i * dt;
    y.push_back(1.0 + 2.0 * t - 3.0 * t * t + 4.0 * t * t * t);
  }
  const auto d = identify::savitzky_golay(y, dt, 5);
  for (int i : {0, 3, 50, 99}) {
    const double t = i * dt;
    EXPECT_NEAR(d[0][i], y[i], 1e-12);
    EXPECT_NEAR(d[1][i], 2.0 - 6.0 * t + 12.0 * t * t, 1e-8);
    EXPECT_NEAR(d[2][i], -6.0 + 24.0 * t, 1e-5);
  }
}

// A noise-free, unquantised log: output error recovers every group to RK4's accuracy.
TEST(IdentifyFit, NoiseFreeLogGivesTheTrueGroups) {
  scenario::Scenario s = fast_axis();
  s.sensors.position.adc_bits = 0;
  const identify::ExcitationRun run = identify::run_excitation(s, short_chirp(kSanitized ? 2.0 : 6.0));
  ASSERT_TRUE(run.completed) << run.message;
  const identify::Identification id = identify::identify_axis(run.log, s, {}, "noise-free");
  const auto truth = Model6::groups_of(s.uncertainty.apply(s.plant), s.load.value_N);
  for (std::size_t k = 0; k < Model6::kGroups; ++k) {
    EXPECT_NEAR(id.fit.groups[k].value / truth[k], 1.0, 2e-3) << Model6::kInfo[k].name;
  }
  EXPECT_LT(id.fit.position.rms, 1e-7);
  // The equation error (docs/identification.md): on an unquantised log every group is plausible and
  // the hydraulic ones within a few per cent.
  std::array<double, Model6::kGroups> ee{};
  std::string why;
  ASSERT_TRUE(identify::equation_error_start(run.log, identify::known_of(s), identify::nominal_groups(s), 10,
                                             ee, why));
  EXPECT_EQ(why, "");
  for (std::size_t k : {Model6::H2, Model6::BU})
    EXPECT_NEAR(ee[k] / truth[k], 1.0, 0.05) << Model6::kInfo[k].name;
}

// The same without the pressure column: position alone, the 12-bit ADC and noise.
TEST(IdentifyFit, PositionOnlyLogWithAdcAndNoise) {
  if (kSanitized) GTEST_SKIP() << "slow under sanitizers";
  scenario::Scenario s = fast_axis();
  s.sensors.position.noise_std_m = 2e-6;
  identify::ExcitationSettings e = short_chirp(10.0);
  e.log_pressure = false;
  const identify::ExcitationRun run = identify::run_excitation(s, e);
  ASSERT_TRUE(run.completed) << run.message;
  ASSERT_FALSE(run.log.has_pressure());
  identify::FitOptions o;
  o.max_relative_std_error = 1.0;
  const identify::Identification id = identify::identify_axis(run.log, s, o, "position only");
  EXPECT_NE(id.fit.start_source.find("nominal"), std::string::npos) << id.fit.start_source;
  const auto truth = Model6::groups_of(s.uncertainty.apply(s.plant), s.load.value_N);
  for (std::size_t k = 0; k < Model6::kGroups; ++k) {
    const auto& g = id.fit.groups[k];
    // Within 4 standard errors of the truth, and the standard error honest (> 0).
    EXPECT_GT(g.std_error, 0.0) << g.name;
    EXPECT_LT(std::abs(g.value - truth[k]), 4.0 * g.std_error + 1e-3 * std::abs(truth[k])) << g.name;
  }
  EXPECT_EQ(id.fit.pressure.samples, 0u);
}

TEST(IdentifyFit, OutputsLoadBackAsAScenarioWithABox) {
  scenario::Scenario s = fast_axis();
  const identify::ExcitationRun run = identify::run_excitation(s, short_chirp(kSanitized ? 2.0 : 4.0));
  ASSERT_TRUE(run.completed);
  const identify::Identification id = identify::identify_axis(run.log, s, {}, "log.csv");
  const std::string toml = identify::identified_toml(id, 3.0);
  const scenario::Scenario back = scenario::parse_scenario(toml, "identified.toml");
  const auto g = Model6::groups_of(back.plant, back.load.value_N);
  for (std::size_t k = 0; k < Model6::kGroups; ++k) EXPECT_NEAR(g[k] / id.fit.groups[k].value, 1.0, 1e-12);
  EXPECT_EQ(back.uncertainty.apply(back.plant).m_kg, back.plant.m_kg);  // the simulated plant is the estimate
  const studies::McBox box = studies::parse_montecarlo_box(toml, "identified.toml", back);
  ASSERT_EQ(box.ranges.size(), 8u);
  // uncertainty.m's half-width: 3 standard errors of log a3.
  const auto m = std::find_if(box.ranges.begin(), box.ranges.end(),
                              [](const studies::McRange& r) { return r.key == "uncertainty.m"; });
  ASSERT_NE(m, box.ranges.end());
  EXPECT_NEAR(m->width, 3.0 * id.fit.groups[Model6::A3].param_std, 1e-12);
  const std::string json = identify::fit_json(id, 3.0);
  EXPECT_FALSE(std::regex_search(json, std::regex(R"([:\[,]\s*-?(inf|nan|NaN|Infinity)\b)"))) << json;
  const auto j = nlohmann::json::parse(json);
  ASSERT_EQ(j["groups"].size(), Model6::kGroups);
  EXPECT_EQ(j["groups"][3]["name"], "h2");
  EXPECT_LT(j["groups"][3]["ci95"][0].get<double>(), j["groups"][3]["estimate"].get<double>());
  EXPECT_EQ(j["correlation"].size(), Model6::kGroups);
}

// ---- bad logs

const char* kHeader = "time_s,current_mA,position_m,load_pressure_Pa\n";

TEST(IdentifyLog, MissingColumnIsNamed) {
  const std::string e =
      expect_identify_error([] { (void)identify::parse_axis_log("time_s,position_m\n0,0\n", "x.csv"); });
  EXPECT_NE(e.find("line 1 (header): the required column 'current_mA' is missing"), std::string::npos) << e;
}

TEST(IdentifyLog, NanNamesLineAndColumn) {
  const std::string text = std::string(kHeader) + "0,1,0,0\n0.001,1,nan,0\n";
  const std::string e = expect_identify_error([&] { (void)identify::parse_axis_log(text, "x.csv"); });
  EXPECT_NE(e.find("x.csv: line 3, column 'position_m': must be finite"), std::string::npos) << e;
}

TEST(IdentifyLog, NotANumberNamesLineAndColumn) {
  const std::string text = std::string(kHeader) + "0,1,0,0\n0.001,one,0,0\n";
  const std::string e = expect_identify_error([&] { (void)identify::parse_axis_log(text, "x.csv"); });
  EXPECT_NE(e.find("line 3, column 'current_mA': 'one' is not a number"), std::string::npos) << e;
}

TEST(IdentifyLog, TimeMustIncrease) {
  const std::string text = std::string(kHeader) + "0,1,0,0\n0.001,1,0,0\n0.001,1,0,0\n";
  const std::string e = expect_identify_error([&] { (void)identify::parse_axis_log(text, "x.csv"); });
  EXPECT_NE(e.find("line 4, column 'time_s': the time must increase strictly"), std::string::npos) << e;
}

TEST(IdentifyLog, GapIsRefused) {
  std::string text = kHeader;
  for (int i = 0; i < 100; ++i) text += std::to_string(i * 1e-3 + (i >= 50 ? 1.0 : 0.0)) + ",1,0,0\n";
  const std::string e = expect_identify_error([&] { (void)identify::parse_axis_log(text, "x.csv"); });
  EXPECT_NE(e.find("line 52, column 'time_s': a gap"), std::string::npos) << e;
}

TEST(IdentifyLog, CsvRoundTrip) {
  identify::AxisLog log;
  log.t_s = {0.0, 0.001};
  log.current_mA = {0.5, -0.25};
  log.position_m = {1e-3, 2e-3};
  const identify::AxisLog back = identify::parse_axis_log(identify::axis_log_csv(log), "rt");
  EXPECT_EQ(back.position_m, log.position_m);
  EXPECT_FALSE(back.has_pressure());
}

TEST(IdentifyFit, TooShortLogIsRefused) {
  const scenario::Scenario s = fast_axis();
  const identify::ExcitationRun run = identify::run_excitation(s, short_chirp(0.5));
  const std::string e =
      expect_identify_error([&] { (void)identify::identify_axis(run.log, s, {}, "short"); });
  EXPECT_NE(e.find("too short"), std::string::npos) << e;
}

TEST(IdentifyFit, ConstantCurrentNamesTheValveGain) {
  const scenario::Scenario s = fast_axis();
  identify::AxisLog log;
  for (int i = 0; i < 3000; ++i) {
    log.t_s.push_back(i * 1e-3);
    log.current_mA.push_back(0.1);
    log.position_m.push_back(1e-6 * i);
  }
  const std::string e = expect_identify_error([&] { (void)identify::identify_axis(log, s, {}, "flat"); });
  EXPECT_NE(e.find("group b_u (valve gain)"), std::string::npos) << e;
  EXPECT_NE(e.find("current_mA is constant"), std::string::npos) << e;
}

// A slow chirp (1-5 Hz) does not reach the hydraulic mode (~200 Hz): the groups that need it are named.
TEST(IdentifyFit, LowBandLogNamesTheGroupsItDoesNotExcite) {
  scenario::Scenario s = fast_axis();
  s.sensors.position.noise_std_m = 2e-6;
  identify::ExcitationSettings e = short_chirp(kSanitized ? 2.0 : 3.0);
  e.f_end_Hz = 5.0;
  e.log_pressure = false;
  const identify::ExcitationRun run = identify::run_excitation(s, e);
  identify::FitOptions o;
  o.max_relative_std_error = 0.05;
  const std::string msg =
      expect_identify_error([&] { (void)identify::identify_axis(run.log, s, o, "slow"); });
  EXPECT_NE(msg.find("too poorly excited to identify"), std::string::npos) << msg;
  EXPECT_NE(msg.find("h2 ("), std::string::npos) << msg;
  EXPECT_NE(msg.find("relative standard error"), std::string::npos) << msg;
}

TEST(IdentifyFit, EveryOptionRuleIsChecked) {
  struct Case {
    void (*set)(identify::FitOptions&);
    const char* message;
  };
  const Case cases[] = {
      {[](identify::FitOptions& o) { o.segment_s = 6.0; },
       "identify.segment_s: must be in [0.05, 5] (got 6)"},
      {[](identify::FitOptions& o) { o.huber_delta = 0.0; },
       "identify.huber_delta: must be finite and > 0 (got 0)"},
      {[](identify::FitOptions& o) { o.max_step_omega = 1.5; },
       "identify.max_step_omega: must be in (0, 1] (got 1.5)"},
      {[](identify::FitOptions& o) { o.max_iterations = 0; },
       "identify.max_iterations: must be in 1..1000 (got 0)"},
      {[](identify::FitOptions& o) { o.bound_factor = 1.0; },
       "identify.bound_factor: must be finite and > 1 (got 1)"},
      {[](identify::FitOptions& o) { o.max_relative_std_error = 0.0; },
       "identify.max_relative_std_error: must be finite and > 0 (got 0)"},
      {[](identify::FitOptions& o) { o.savgol_half_width = 1; },
       "identify.savgol_half_width: must be in 2..200 (got 1)"},
      {[](identify::FitOptions& o) { o.validation_fraction = 0.6; },
       "identify.validation_fraction: must be in [0, 0.5] (the held-out part at least segment_s long) (got 0.6)"},
      {[](identify::FitOptions& o) { o.validation_fraction = -0.1; },
       "identify.validation_fraction: must be in [0, 0.5] (the held-out part at least segment_s long) (got -0.1)"},
  };
  for (const Case& c : cases) {
    identify::FitOptions o;
    c.set(o);
    EXPECT_EQ(o.validate(), c.message);
  }
  EXPECT_EQ(identify::FitOptions{}.validate(), "");
}

// The held-out part must hold one free run of segment_s: 3 s of log, 10 % held out (0.3 s) < 0.5 s.
TEST(IdentifyFit, ValidationPartShorterThanASegmentIsRefused) {
  const scenario::Scenario s = fast_axis();
  const identify::ExcitationRun run = identify::run_excitation(s, short_chirp(3.0));
  ASSERT_TRUE(run.completed);
  identify::FitOptions o;
  o.validation_fraction = 0.1;
  const std::string e = expect_identify_error([&] { (void)identify::identify_axis(run.log, s, o, "x"); });
  EXPECT_NE(e.find("identify.validation_fraction: must leave a held-out part at least identify.segment_s = 0.5 s "
                   "long (got 0.1 of the log's 3 s: 0.299 s)"),
            std::string::npos)
      << e;
}

// Identification on a plant with effects model (6) lacks (docs/identification.md, "A plant the model
// lacks"): the two-chamber single-rod axis with its 100 Hz valve (scenarios/axes/single_rod_1khz.toml),
// a 1-30 Hz multisine, position only; the last quarter of the log is held out of the fit. The
// identified model's free runs (0.5 s from the logged state) match the held-out position within
// the stated bound, and far better than the nominal plant's.
TEST(IdentifyValidation, TwoChamberPlantHeldOutPositionMatches) {
  if (kSanitized) GTEST_SKIP() << "slow under sanitizers";
  const scenario::Scenario s =
      scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/axes/single_rod_1khz.toml");
  ASSERT_EQ(s.true_plant.model, sim::PlantModel::TwoChamber);
  identify::ExcitationSettings e = short_chirp(8.0);
  e.signal = identify::ExcitationSignal::Multisine;
  e.f_end_Hz = 30.0;
  e.log_pressure = false;
  const identify::ExcitationRun run = identify::run_excitation(s, e);
  ASSERT_TRUE(run.completed) << run.message;
  identify::FitOptions o;
  o.validation_fraction = 0.25;
  o.max_relative_std_error = 10.0;  // the groups are not what is judged here (docs say why)
  const identify::Identification id = identify::identify_axis(run.log, s, o, "single rod");
  const identify::Validation& v = id.fit.validation;
  EXPECT_EQ(id.fit.fit_rows, 6001u);
  EXPECT_EQ(v.first_row, 6001u);
  EXPECT_EQ(v.rows, 2000u);
  EXPECT_EQ(v.windows, 4u);
  EXPECT_TRUE(id.fit.groups[Model6::A1].fixed);  // k = 0: no spring, given
  EXPECT_EQ(id.fit.groups[Model6::A1].value, 0.0);
  // The stated bound (docs/identification.md): RMS <= 40 um, max <= 150 um (the ADC step is 21 um).
  EXPECT_LT(v.position_rms_m, 40e-6);
  EXPECT_LT(v.position_max_abs_m, 150e-6);
  EXPECT_LT(v.position_rms_m, 0.1 * v.nominal_position_rms_m);
  // The fit never saw those rows: the fit's own residual is over rows [0, 6001) only.
  EXPECT_EQ(id.fit.position.samples, 6001u);
  const auto j = nlohmann::json::parse(identify::fit_json(id, 3.0));
  EXPECT_NEAR(j["validation"]["position_rms_um"].get<double>(), v.position_rms_m * 1e6, 1e-9);
  EXPECT_EQ(j["validation"]["rows"].get<std::size_t>(), 2000u);
  const std::string csv = identify::fit_csv(id, run.log);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 8002);
  EXPECT_NE(identify::validation_summary(id).find("position error rms"), std::string::npos);
}

TEST(IdentifyFit, StillPistonNamesTheMechanicalGroups) {
  const scenario::Scenario s = fast_axis();
  identify::AxisLog log;
  for (int i = 0; i < 3000; ++i) {
    log.t_s.push_back(i * 1e-3);
    log.current_mA.push_back(std::sin(i * 0.01));
    log.position_m.push_back(0.001);
  }
  const std::string e = expect_identify_error([&] { (void)identify::identify_axis(log, s, {}, "still"); });
  EXPECT_NE(
      e.find("group a1 (k/m) and the mechanical groups are not excited: the column position_m is constant"),
      std::string::npos)
      << e;
}

TEST(IdentifyFit, OptionsAreChecked) {
  const scenario::Scenario s = fast_axis();
  identify::FitOptions o;
  o.segment_s = 0.0;
  const std::string e = expect_identify_error([&] { (void)identify::identify_axis({}, s, o, "x"); });
  EXPECT_NE(e.find("identify.segment_s: must be in [0.05, 5] (got 0)"), std::string::npos) << e;
}

// ---- excitation settings

TEST(IdentifyExcitation, TableAndOverridesAreRead) {
  std::vector<scenario::Override> rest;
  const auto e = identify::parse_excitation("[excitation]\nsignal = \"multisine\"\namplitude_mA = 2.5\n",
                                            "f.toml", {{"excitation.tones", "12"}, {"plant.m", "11"}}, rest);
  EXPECT_EQ(e.signal, identify::ExcitationSignal::Multisine);
  EXPECT_EQ(e.amplitude_mA, 2.5);
  EXPECT_EQ(e.tones, 12);
  ASSERT_EQ(rest.size(), 1u);
  EXPECT_EQ(rest[0].key, "plant.m");
  // The multisine stays within its amplitude.
  const identify::ExcitationGenerator gen(e);
  double peak = 0;
  for (int k = 0; k < 20000; ++k) peak = std::max(peak, std::abs(gen.current_mA(k * 1e-3)));
  EXPECT_LE(peak, 2.5);
  EXPECT_GT(peak, 0.9 * 2.5);
}

TEST(IdentifyExcitation, BadSettingsAreNamed) {
  std::vector<scenario::Override> rest;
  auto msg = [&](const std::string& toml, std::vector<scenario::Override> sets = {}) {
    try {
      const auto e = identify::parse_excitation(toml, "f.toml", sets, rest);
      if (auto v = e.validate(1e-3, 0.043); !v.empty()) return v;
    } catch (const scenario::ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  // The one reader of described keys (ehs/config/key_reader.hpp): the key, the rule, the value.
  EXPECT_EQ(msg("[excitation]\namplitud_mA = 1\n"),
            "f.toml: unknown key 'excitation.amplitud_mA'; did you mean 'excitation.amplitude_mA'? "
            "(docs/identification.md lists every excitation key)");
  EXPECT_EQ(msg("[excitation]\nsignal = \"prb\"\n"),
            "f.toml: excitation.signal: \"prb\" is not allowed; one of: chirp, multisine, prbs, velocity_ramps");
  EXPECT_EQ(msg("[excitation]\nduration_s = \"long\"\n"),
            "f.toml: excitation.duration_s: must be a number in s (in (0, 3600]) (got 'long')");
  EXPECT_EQ(msg("[excitation]\nprbs_register_bits = 4.5\n"),
            "f.toml: excitation.prbs_register_bits: must be an integer (in 2..24) (got 4.5)");
  EXPECT_EQ(msg("", {{"excitation.signl", "prbs"}}),
            "--set: unknown key 'excitation.signl'; did you mean 'excitation.signal'? "
            "(docs/identification.md lists every excitation key)");
  EXPECT_EQ(msg("", {{"excitation.duration_s", "long"}}),
            "--set: excitation.duration_s: 'long' is not a number (in s)");  // the scenario's --set rule
  EXPECT_EQ(msg("", {{"excitation.signal", "prb"}}),
            "--set: excitation.signal: \"prb\" is not allowed; one of: chirp, multisine, prbs, velocity_ramps");
  EXPECT_EQ(msg("[excitation]\nsignal = \"prbs\"\nprbs_clock_s = 0.0005\n"),
            "excitation.prbs_clock_s: must be >= the sample time 0.001 s (got 0.0005)");
  EXPECT_EQ(msg("[excitation]\nsignal = \"prbs\"\nprbs_register_bits = 4\nprbs_seed = 16\n"),
            "excitation.prbs_seed: must be < 2^excitation.prbs_register_bits = 16 (got 16)");
  EXPECT_EQ(msg("[excitation]\nprbs_register_bits = 25\n"),
            "f.toml: excitation.prbs_register_bits: must be in 2..24 (got 25)");  // at the file: the reader checks the range
  EXPECT_EQ(msg("[excitation]\nprbs_seed = 0\n"),
            "f.toml: excitation.prbs_seed: must be in 1..16777215 (< 2^prbs_register_bits) (got 0)");
  EXPECT_EQ(msg("[excitation]\nsignal = \"velocity_ramps\"\nramp_speed_min_m_per_s = 0.2\n"),
            "excitation.ramp_speed_min_m_per_s: must be < excitation.ramp_speed_max_m_per_s = 0.15 (got 0.2)");
  EXPECT_EQ(msg("[excitation]\nsignal = \"velocity_ramps\"\nramp_travel_m = 0.02\nsetpoint_m = 0.005\n"),
            "excitation.ramp_travel_m: |setpoint_m| + travel must be inside half the stroke, < 0.0215 m (got 0.025)");
  EXPECT_EQ(msg("[excitation]\nramp_plateaus = 1\n"), "f.toml: excitation.ramp_plateaus: must be in 2..100 (got 1)");
  EXPECT_EQ(msg("", {{"excitation.amplitude_mA", "-1"}}),
            "excitation.amplitude_mA: must be finite and > 0 (got -1)");
  EXPECT_EQ(msg("[excitation]\nf_start_Hz = 10.0\nf_end_Hz = 5.0\n"),
            "excitation.f_end_Hz: must be > excitation.f_start_Hz = 10 (got 5)");
  EXPECT_EQ(msg("[excitation]\nf_end_Hz = 600.0\n"),
            "excitation.f_end_Hz: must be < half the sample rate, 500 Hz (got 600)");
  EXPECT_EQ(msg("[excitation]\nsetpoint_m = 0.03\n"),
            "excitation.setpoint_m: must be inside half the stroke, |x| < 0.0215 m (got 0.03)");
}

TEST(IdentifyExcitation, KeysAreDocumented) {
  std::ifstream in(std::string(EHS_SOURCE_DIR) + "/docs/identification.md");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(identify::excitation_keys_markdown()), std::string::npos)
      << "docs/identification.md lacks the current table of [excitation] keys:\n"
      << identify::excitation_keys_markdown();
}

TEST(IdentifyFit, OptionsAreDocumented) {
  std::ifstream in(std::string(EHS_SOURCE_DIR) + "/docs/identification.md");
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_NE(ss.str().find(identify::fit_options_markdown()), std::string::npos)
      << "docs/identification.md lacks the current table of the fit's settings:\n"
      << identify::fit_options_markdown();
}

TEST(IdentifyExcitation, ExperimentStaysInsideTheStroke) {
  const scenario::Scenario s = fast_axis();
  const identify::ExcitationRun run = identify::run_excitation(s, short_chirp(kSanitized ? 2.0 : 20.0));
  ASSERT_TRUE(run.completed) << run.message;
  double xmax = 0;
  for (double x : run.x1_true_m) xmax = std::max(xmax, std::abs(x));
  EXPECT_LT(xmax, 0.5 * s.axis.stroke_m);
  EXPECT_GT(xmax, 1e-3);  // it moved
  ASSERT_TRUE(run.log.has_pressure());
}

// ---- PRBS and the friction ramps

// Every register length's taps give the maximal period 2^n - 1 (each nonzero state once).
TEST(IdentifyPrbs, EveryRegisterLengthIsMaximal) {
  for (int n = 2; n <= (kSanitized ? 18 : 24); ++n) {
    identify::Prbs r(n, 1);
    std::uint64_t period = 0;
    do {
      (void)r.next();
      ++period;
    } while (r.state() != 1u && period <= (1ull << n));
    EXPECT_EQ(period, (1ull << n) - 1) << "n = " << n;
  }
}

TEST(IdentifyPrbs, CurrentIsPlusMinusAmplitudeSeededAndClocked) {
  identify::ExcitationSettings e;
  e.signal = identify::ExcitationSignal::Prbs;
  e.amplitude_mA = 2.0;
  e.fade_s = 0.0;
  e.prbs_clock_s = 0.004;
  e.duration_s = 10.0;
  const identify::ExcitationGenerator a(e);
  e.prbs_seed = 77;
  const identify::ExcitationGenerator b(e);
  int differ = 0, changes = 0, plus = 0;
  for (int k = 0; k < 10000; ++k) {
    const double t = k * 1e-3, u = a.current_mA(t);
    EXPECT_EQ(std::abs(u), 2.0);
    plus += u > 0;
    differ += u != b.current_mA(t);
    if (k % 4 != 0) {
      EXPECT_EQ(u, a.current_mA(t - 1e-3)) << "held over a clock of 4 ms";
    } else if (k > 0) {
      changes += u != a.current_mA(t - 1e-3);
    }
  }
  EXPECT_GT(differ, 1000);                // another seed, another sequence
  EXPECT_NEAR(plus / 10000.0, 0.5, 0.05);  // balanced
  EXPECT_GT(changes, 800);                 // about half of the 2500 clocks switch
}

TEST(IdentifyPrbs, LogIdentifiesTheAxis) {
  if (kSanitized) GTEST_SKIP() << "slow under sanitizers";
  scenario::Scenario s = fast_axis();
  s.sensors.position.noise_std_m = 2e-6;
  s.sensors.pressure.noise_std_Pa = 2e4;
  identify::ExcitationSettings e = short_chirp(8.0);
  e.signal = identify::ExcitationSignal::Prbs;
  const identify::ExcitationRun run = identify::run_excitation(s, e);
  ASSERT_TRUE(run.completed) << run.message;
  const identify::Identification id = identify::identify_axis(run.log, s, {}, "prbs");
  const auto truth = Model6::groups_of(s.uncertainty.apply(s.plant), s.load.value_N);
  // a1: the PRBS's spectrum is flat, little of it at the spring's low frequencies (docs say).
  for (std::size_t k = Model6::A2; k < Model6::kGroups; ++k)
    EXPECT_NEAR(id.fit.groups[k].value / truth[k], 1.0, 0.01) << Model6::kInfo[k].name;
}

TEST(IdentifyRamps, ScheduleRunsBothWaysAtEverySpeed) {
  identify::ExcitationSettings e;
  e.signal = identify::ExcitationSignal::VelocityRamps;
  const auto ph = identify::ramp_schedule(e);
  ASSERT_EQ(ph.size(), 2u + 4u * static_cast<std::size_t>(e.ramp_plateaus));
  EXPECT_EQ(ph[0].v_m_per_s, -e.ramp_speed_max_m_per_s);  // to the start
  EXPECT_NEAR(ph[2].v_m_per_s, e.ramp_speed_min_m_per_s, 1e-15);
  EXPECT_NEAR(ph[4].v_m_per_s, -e.ramp_speed_min_m_per_s, 1e-15);
  EXPECT_NEAR(ph[ph.size() - 2].v_m_per_s, -e.ramp_speed_max_m_per_s, 1e-15);
  const identify::ExcitationGenerator g(e, 100.0);
  EXPECT_DOUBLE_EQ(g.duration_s(), ph.back().t1_s);
  double lo = 0, hi = 0, last = 0;
  for (double t = 0; t < g.duration_s(); t += 1e-3) {
    const double x = g.setpoint_m(t);
    lo = std::min(lo, x);
    hi = std::max(hi, x);
    EXPECT_LE(std::abs(x - last), e.ramp_speed_max_m_per_s * 1e-3 + 1e-12);  // continuous
    last = x;
  }
  EXPECT_NEAR(lo, -e.ramp_travel_m, 1e-9);
  EXPECT_NEAR(hi, e.ramp_travel_m, 1e-9);
  EXPECT_DOUBLE_EQ(g.current_mA(ph[2].t0_s + 0.01), 100.0 * e.ramp_speed_min_m_per_s);  // the feed-forward
}

// The friction curve from the ramps of a synthetic log (the fast axis, its plant as the model, 2 um
// position noise before the 12-bit ADC, 20 kPa pressure noise): the shipped friction (33) within
// the stated tolerance (docs/identification.md): F_s 3 %, c_s 7 %, b + f_v 1 %; F_c given at the
// paper's tanh slope; the load within 1 N.
TEST(IdentifyRamps, FrictionFitRecoversTheShippedCurve) {
  scenario::Scenario s = fast_axis();
  s.uncertainty = sim::Uncertainty{};
  s.sensors.position.noise_std_m = 2e-6;
  s.sensors.pressure.noise_std_Pa = 2e4;
  identify::ExcitationSettings e;
  e.signal = identify::ExcitationSignal::VelocityRamps;
  if (kSanitized) e.ramp_speed_min_m_per_s = 0.01;  // a shorter schedule
  const identify::ExcitationRun run = identify::run_excitation(s, e);
  ASSERT_TRUE(run.completed) << run.message;
  const identify::FrictionFit f = identify::fit_friction(run.log, e, s);
  const sim::FrictionParams& t = s.friction;  // the scenario's, as shipped
  EXPECT_EQ(f.plateaus.size(), 2u * static_cast<std::size_t>(e.ramp_plateaus));
  EXPECT_TRUE(f.fc_given);
  EXPECT_EQ(f.friction.fc_N, t.fc_N);
  EXPECT_NEAR(f.friction.fs_N / t.fs_N, 1.0, 0.03);
  EXPECT_NEAR(f.friction.cs_m_per_s / t.cs_m_per_s, 1.0, 0.07);
  const double b = s.plant.b_Ns_per_m;
  EXPECT_NEAR((f.friction.fv_Ns_per_m + b) / (t.fv_Ns_per_m + b), 1.0, 0.01);
  EXPECT_NEAR(f.load_N, s.load.value_N, 1.0);
  EXPECT_GT(f.fs_se, 0.0);
  const auto j = nlohmann::json::parse(identify::friction_json(f, "ramps"));
  EXPECT_EQ(j["plateaus"].size(), f.plateaus.size());
  EXPECT_TRUE(j["fc_given"].get<bool>());
}

TEST(IdentifyRamps, FrictionFitNeedsRampsAndPressure) {
  const scenario::Scenario s = fast_axis();
  identify::ExcitationSettings e;
  identify::AxisLog log;
  log.t_s = {0.0, 0.001};
  log.current_mA = {0.0, 0.0};
  log.position_m = {0.0, 0.0};
  std::string m = expect_identify_error([&] { (void)identify::fit_friction(log, e, s); });
  EXPECT_NE(m.find("excitation.signal must be \"velocity_ramps\""), std::string::npos) << m;
  e.signal = identify::ExcitationSignal::VelocityRamps;
  m = expect_identify_error([&] { (void)identify::fit_friction(log, e, s); });
  EXPECT_NE(m.find("the log has no load_pressure_Pa column"), std::string::npos) << m;
  log.load_pressure_Pa = {0.0, 0.0};
  m = expect_identify_error([&] { (void)identify::fit_friction(log, e, s); });
  EXPECT_NE(m.find("rows of the log after its settling (at least 10 are needed"), std::string::npos) << m;
}

// Position only (docs/identification.md): the chirp from 0.3 Hz at 10 mA (position loop 600 mA/m)
// meets the targets where the band from 1 Hz did not (h3 6.8 %, a2 5.8 % worst of 20). Shrunk: 3
// draws of 10 s.
TEST(IdentifyRecovery, PositionOnlyLowStartChirpIsRecovered) {
  if (kSanitized) GTEST_SKIP() << "slow under sanitizers";
  const scenario::Scenario s = fast_axis();
  identify::RecoveryOptions o;
  o.draws = 3;
  o.excitation.duration_s = 10.0;
  o.excitation.log_pressure = false;
  o.excitation.amplitude_mA = 10.0;
  o.excitation.f_start_Hz = 0.3;
  o.excitation.position_gain_mA_per_m = 600.0;  // holds the 0.3 Hz excursions inside half the stroke
  const identify::RecoveryStudy r = identify::run_recovery_study(s, o);
  for (const auto& d : r.draws) EXPECT_TRUE(d.error.empty()) << d.error;
  for (const auto& g : r.groups) {
    EXPECT_LT(g.worst_abs_rel_error, 0.05) << g.name;
    EXPECT_GE(g.covered, 2u) << g.name;
  }
  EXPECT_LT(r.max_abs_position_m, 0.5 * s.axis.stroke_m);  // inside half the stroke
  EXPECT_GT(r.max_abs_position_m, 5e-3);
}

// ---- the recovery study's targets: each rule of the verdict broken once

TEST(IdentifyRecovery, VerdictNamesEachMissedTarget) {
  identify::GroupSummary g;
  g.name = "h3";
  g.median_abs_rel_error = 0.019;
  g.worst_abs_rel_error = 0.049;
  g.covered = 17;
  g.counted = 20;
  EXPECT_EQ(identify::recovery_verdict(g, 20), "met");
  g.worst_abs_rel_error = 0.068;
  EXPECT_EQ(identify::recovery_verdict(g, 20), "not met: worst 6.8 % > 5 %");
  g.worst_abs_rel_error = 0.04;
  g.median_abs_rel_error = 0.025;
  EXPECT_EQ(identify::recovery_verdict(g, 20), "not met: median 2.5 % > 2 %");
  g.median_abs_rel_error = 0.01;
  g.covered = 16;
  EXPECT_EQ(identify::recovery_verdict(g, 20), "not met: interval 16 of 20 < 85 %");
  g.covered = 18;
  g.counted = 18;
  EXPECT_EQ(identify::recovery_verdict(g, 20), "not met: 2 of 20 draws refused or failed");
}

// ---- the recovery study, shrunk (docs/identification.md has the full 20 draws of `ehs recovery`)

TEST(IdentifyRecovery, SeededDrawsAreRecovered) {
  if (kSanitized) GTEST_SKIP() << "slow under sanitizers";
  const scenario::Scenario s = fast_axis();
  identify::RecoveryOptions o;
  o.draws = 3;
  o.excitation.duration_s = 8.0;
  const identify::RecoveryStudy r = identify::run_recovery_study(s, o);
  for (const auto& d : r.draws) EXPECT_TRUE(d.error.empty()) << d.error;
  for (const auto& g : r.groups) {
    EXPECT_EQ(g.counted, 3u);
    EXPECT_LT(g.worst_abs_rel_error, 0.05) << g.name;
    EXPECT_GE(g.covered, 2u) << g.name;
  }
  // Draws differ (seeded), and the same seed gives the same draws.
  EXPECT_NE(r.draws[0].truth[0], r.draws[1].truth[0]);
  const std::string md = identify::recovery_markdown(r);
  EXPECT_NE(md.find("| h2 |"), std::string::npos);
  EXPECT_NE(md.find("Targets (docs/identification.md): median <= 2 %, worst <= 5 %"), std::string::npos) << md;
}

}  // namespace

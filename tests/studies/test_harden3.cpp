// SPDX-License-Identifier: BSD-3-Clause
// Third hardening round of the real-time core and its C ABI: a streamed setpoint far beyond the
// stroke never gives a non-finite reference_m (it is clamped to the stroke), random streamed
// setpoints keep every output field finite, and an infinite observer gain is refused by name.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <fstream>
#include <map>
#include <functional>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "ehs/config/controller_config.hpp"
#include "ehs/config/ehs_config.h"
#include "ehs/scenario/scenario.hpp"
#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/setpoint_shaper.hpp"
#include "ehs/model/normal_form.hpp"
#include "ehs/rt/ehs_rt.h"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"

using namespace ehs::rt;

namespace {

std::vector<std::pair<const char*, std::function<std::unique_ptr<AxisController>()>>> controllers() {
  return {{"proposed", [] { return std::make_unique<HgesoBacksteppingController>(HgesoControllerParams{}); }},
          {"backstepping", [] { return std::make_unique<ConventionalBackstepping>(ConventionalBacksteppingParams{}); }},
          {"backstepping_tuned",
           [] { return std::make_unique<ConventionalBackstepping>(tuned_1khz_variant(ConventionalBacksteppingParams{})); }},
          {"pid", [] { return std::make_unique<PidController>(PidControllerParams{}); }},
          {"ladrc", [] { return std::make_unique<LadrcController>(LadrcControllerParams{}); }}};
}

void expect_finite(const char* name, const AxisOutput& out, std::size_t k) {
  EXPECT_TRUE(std::isfinite(out.current_mA)) << name << " sample " << k;
  EXPECT_TRUE(std::isfinite(out.reference_m)) << name << " sample " << k;
  EXPECT_TRUE(std::isfinite(out.k_d)) << name << " sample " << k;
  for (double z : out.z_hat) EXPECT_TRUE(std::isfinite(z)) << name << " sample " << k;
  for (double d : out.diagnostics) EXPECT_TRUE(std::isfinite(d)) << name << " sample " << k;
}

}  // namespace

// 1e308 streamed as position only for two samples: the shaper's state would overflow to Inf.
TEST(StreamedSetpointHarden, FarBeyondTheStrokeIsClampedNotInfinite) {
  for (const auto& [name, make] : controllers()) {
    auto c = make();
    const double Ts = c->sample_time_s();
    AxisOutput out;
    AxisInput in{0.0, 0.0};
    in.load_pressure_Pa = 0.0;  // for the (72) forms that use the sensor
    in.setpoint_m = 0.0;
    ASSERT_GE(static_cast<int>(c->step(in, out)), 0) << name;
    for (int k = 1; k <= 3; ++k) {
      in.time_s = k * Ts;
      in.setpoint_m = k <= 2 ? 1e308 : -1e308;
      const Status st = c->step(in, out);
      EXPECT_NE(st, Status::NonFiniteCommand) << name << " sample " << k;
      expect_finite(name, out, static_cast<std::size_t>(k));
      EXPECT_LE(std::fabs(out.reference_m), AxisSettings{}.stroke_m) << name;
    }
  }
}

// Seeded random streams (position only, or with derivatives) of plausible, huge and extreme
// values: every output field finite at every sample. Seed and count are fixed (replayable).
TEST(StreamedSetpointHarden, RandomStreamsKeepEveryOutputFinite) {
  constexpr std::uint64_t kSeed = 18;
  constexpr int kSamples = 4000;
  std::mt19937_64 g(kSeed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  auto pick = [&](double scale) {
    switch (g() % 8) {
      case 0: return std::numeric_limits<double>::max() * (g() & 1 ? 1 : -1);
      case 1: return 1e308 * unit(g);
      case 2: return 1e30 * unit(g);
      case 3: return std::numeric_limits<double>::quiet_NaN();
      default: return scale * unit(g);
    }
  };
  for (const auto& [name, make] : controllers()) {
    auto c = make();
    const double Ts = c->sample_time_s();
    AxisOutput out;
    for (int k = 0; k < kSamples; ++k) {
      AxisInput in{k * Ts, 0.001 * unit(g)};
      in.load_pressure_Pa = 1e5 * unit(g);
      in.setpoint_m = pick(0.02);
      if (g() % 3 == 0) {
        in.setpoint_velocity_m_s = pick(0.1);
        in.setpoint_acceleration_m_s2 = pick(1.0);
        in.setpoint_jerk_m_s3 = pick(20.0);
      }
      (void)c->step(in, out);
      expect_finite(name, out, static_cast<std::size_t>(k));
      if (::testing::Test::HasFailure()) return;
    }
  }
}

// The rule of observer_Lc1..4 is "finite, NaN = designed": +-Inf is neither, and is refused.
TEST(RtCAbiRules, InfiniteObserverGainIsRefusedByName) {
  for (const double bad : {INFINITY, -INFINITY}) {
    ehs_rt_params p;
    ehs_rt_default_params(&p);
    p.observer_Lc1 = bad;
    ehs_rt_controller* h = nullptr;
    char err[256] = {0};
    EXPECT_NE(ehs_rt_create(&p, &h, err, sizeof err), EHS_RT_OK);
    EXPECT_EQ(h, nullptr);
    EXPECT_NE(std::string(err).find("Lc1 = "), std::string::npos) << err;
    EXPECT_NE(std::string(err).find("must be finite"), std::string::npos) << err;
  }
}

// The configuration library bounds the nesting before toml++ (whose recursion on a deeply dotted
// header or key overflowed the stack: SIGSEGV) and before the JSON conversion.
TEST(ConfigLibraryLimits, DeepTomlAndJsonAreRefusedNotACrash) {
  std::string header = "[";
  for (int i = 0; i < 40000; ++i) header += "a.";
  header += "b]\nx = 1\n";
  std::string dotted = "[controller]\n";
  for (int i = 0; i < 40000; ++i) dotted += "a.";
  dotted += "b = 1\n";
  std::string inline_tables = "[controller]\nk1 = ";
  for (int i = 0; i < 40000; ++i) inline_tables += "[";
  for (const std::string* text : {&header, &dotted, &inline_tables}) {
    ehs_rt_controller* h = nullptr;
    char err[512] = {0};
    EXPECT_NE(ehs_config_create_from_toml(text->c_str(), &h, err, sizeof err), EHS_RT_OK);
    EXPECT_EQ(h, nullptr);
    EXPECT_NE(std::string(err).find("nesting deeper than 16 levels"), std::string::npos) << err;
  }
  std::string json = "{\"controller\": ";
  for (int i = 0; i < 100000; ++i) json += "[";
  for (int i = 0; i < 100000; ++i) json += "]";
  json += "}";
  ehs_rt_controller* h = nullptr;
  char err[512] = {0};
  EXPECT_NE(ehs_config_create_from_json(json.c_str(), &h, err, sizeof err), EHS_RT_OK);
  EXPECT_NE(std::string(err).find("nesting deeper than 16 levels"), std::string::npos) << err;
  // The shipped kind of text still loads.
  EXPECT_EQ(ehs_config_create_from_toml("[controller]\ntype = \"proposed\"\n", &h, err, sizeof err), EHS_RT_OK) << err;
  ehs_rt_destroy(h);
}

// The four doors: the same bad setting (tests/data/four_doors.tsv, also fed to `ehs run --set` and
// ehs.load by tests/python/test_harden3.py) through the scenario loader, the C ABI and the
// configuration library; each names the same key and holds the same rule.
namespace {
struct DoorCase {
  std::string key, value, rule;
};
std::vector<DoorCase> door_cases() {
  std::ifstream in(std::string(EHS_SOURCE_DIR) + "/tests/data/four_doors.tsv");
  std::vector<DoorCase> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto a = line.find('\t'), b = line.find('\t', a + 1);
    out.push_back({line.substr(0, a), line.substr(a + 1, b - a - 1), line.substr(b + 1)});
  }
  return out;
}
}  // namespace

TEST(FourDoors, TheSameKeyAndRuleOnEveryDoor) {
  const std::map<std::string, double ehs_rt_params::*> c_field = {
      {"plant.Ps", &ehs_rt_params::Ps_Pa},   {"plant.Ap", &ehs_rt_params::Ap_m2}, {"plant.beta_e", &ehs_rt_params::beta_e_Pa},
      {"plant.kv", &ehs_rt_params::kv_m_per_mA}, {"plant.Vt", &ehs_rt_params::Vt_m3}, {"plant.m", &ehs_rt_params::m_kg},
      {"controller.k4", &ehs_rt_params::k4}, {"plant.area_ratio", &ehs_rt_params::area_ratio},
      {"axis.rated_current_mA", &ehs_rt_params::rated_current_mA}};
  const std::map<std::string, double ehs_rt_backstepping_params::*> c_backstepping_field = {
      {"backstepping.load_force_N", &ehs_rt_backstepping_params::load_force_N}};
  const auto cases = door_cases();
  ASSERT_GE(cases.size(), 14u);
  for (const auto& c : cases) {
    const std::string want_key = c.key + ":";
    // The scenario loader (ehs run --set, ehs.load).
    std::string loader;
    try {
      (void)ehs::scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/paper/experiment_1khz.toml",
                                   {{c.key, c.value}});
    } catch (const ehs::scenario::ScenarioError& e) {
      loader = e.what();
    }
    // The C ABI: the proposed controller's struct, or the baseline's for its own keys.
    ehs_rt_controller* h = nullptr;
    char err[512] = {0};
    if (c_backstepping_field.count(c.key)) {
      ehs_rt_backstepping_params p;
      ehs_rt_default_backstepping_params(&p, EHS_RT_BACKSTEPPING_PRINTED);
      p.*c_backstepping_field.at(c.key) = std::stod(c.value);
      EXPECT_NE(ehs_rt_create_backstepping(&p, &h, err, sizeof err), EHS_RT_OK) << c.key << " = " << c.value;
    } else {
      ehs_rt_params p;
      ehs_rt_default_params(&p);
      ASSERT_TRUE(c_field.count(c.key)) << c.key;
      p.*c_field.at(c.key) = std::stod(c.value);
      EXPECT_NE(ehs_rt_create(&p, &h, err, sizeof err), EHS_RT_OK) << c.key << " = " << c.value;
    }
    const std::string abi = err;
    // The configuration library.
    const auto dot = c.key.find('.');
    std::string v = c.value;
    if (v.find_first_of(".eE") == std::string::npos) v += ".0";
    const std::string text = "[" + c.key.substr(0, dot) + "]\n" + c.key.substr(dot + 1) + " = " + v + "\n";
    char err2[512] = {0};
    EXPECT_NE(ehs_config_create_from_toml(text.c_str(), &h, err2, sizeof err2), EHS_RT_OK) << text;
    const std::string config = err2;
    for (const auto& [door, msg] : {std::pair<const char*, const std::string*>{"loader", &loader}, {"C ABI", &abi},
                                    {"config", &config}}) {
      EXPECT_NE(msg->find(want_key), std::string::npos) << door << ": " << c.key << " = " << c.value << ": " << *msg;
      EXPECT_NE(msg->find(c.rule), std::string::npos) << door << ": " << c.key << " = " << c.value << ": " << *msg;
    }
  }
}

// The controller's joint rules (ehs/rt/plausibility.hpp) on every C ABI struct that holds a plant,
// on the run-time update, and in a continuous scenario (which creates no sampled controller; the
// loader calls the same function).
TEST(FourDoors, JointRulesOnEveryControllerWithAPlantAndInEveryMode) {
  const std::string rule = "axis.rated_current_mA: must give a valve opening plant.kv * axis.rated_current_mA";
  char err[512] = {0};
  ehs_rt_controller* h = nullptr;
  ehs_rt_params a;
  ehs_rt_default_params(&a);
  a.rated_current_mA = 0.05;
  EXPECT_EQ(ehs_rt_create(&a, &h, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_NE(std::string(err).find(rule), std::string::npos) << err;
  ehs_rt_backstepping_params b;
  ehs_rt_default_backstepping_params(&b, EHS_RT_BACKSTEPPING_TUNED);
  b.rated_current_mA = 5e4;
  EXPECT_EQ(ehs_rt_create_backstepping(&b, &h, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_NE(std::string(err).find(rule), std::string::npos) << err;
  ehs_rt_ladrc_params l;
  ehs_rt_default_ladrc_params(&l);
  l.rated_current_mA = 0.05;
  EXPECT_EQ(ehs_rt_create_ladrc(&l, &h, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_NE(std::string(err).find(rule), std::string::npos) << err;
  // The shipped values pass; a running controller refuses the change and keeps its parameters.
  ehs_rt_default_params(&a);
  ASSERT_EQ(ehs_rt_create(&a, &h, err, sizeof err), EHS_RT_OK) << err;
  a.rated_current_mA = 0.05;
  EXPECT_EQ(ehs_rt_update_params(h, &a, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_NE(std::string(err).find(rule), std::string::npos) << err;
  ehs_rt_destroy(h);
  // A continuous scenario: the same message from the loader.
  std::string msg;
  try {
    (void)ehs::scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/paper/fig1_sine.toml",
                                 {{"axis.rated_current_mA", "0.05"}});
  } catch (const ehs::scenario::ScenarioError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find(rule), std::string::npos) << msg;
  msg.clear();
  try {
    (void)ehs::scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/paper/fig1_sine.toml",
                                 {{"backstepping.load_force_N", "6000"}});
  } catch (const ehs::scenario::ScenarioError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("backstepping.load_force_N: must be below the piston's largest force plant.Ps * plant.Ap"),
            std::string::npos)
      << msg;
}

// Position-only streaming of a jerk-limited S-curve (0 -> 20 mm -> -10 mm; v 0.1 m/s, a 1 m/s^2,
// j 20 m/s^3) at 1 kHz, on the closed loop of a small plant model (the nominal plant linearised
// at rest, exactly discretised). The error against the streamed profile: with its exact
// derivatives, position only through the cubic fit (reference.shaper_bandwidth_rad_s = inf, the
// default), and position only through the shaper (w^4/(s+w)^4 at 100 rad/s, about 40 ms behind;
// the default up to C ABI 1.6).
namespace {
struct ProfilePoint {
  double r, rd, rdd, rddd;
};
// Exact integration of a piecewise-constant jerk: every segment is a whole number of 1 ms samples.
std::vector<ProfilePoint> s_curve(double Ts) {
  const double j = 20.0, a = 1.0, v = 0.1, Tj = a / j;  // 50 ms of jerk, 50 ms at a, 50 ms of jerk
  std::vector<std::pair<double, double>> segs;          // (jerk, duration)
  auto move = [&](double distance) {
    const double s = distance > 0 ? 1.0 : -1.0;
    const double accel_dist = v * (v / a + Tj);  // accelerate and decelerate: 2 x v (v/a + Tj) / 2
    const double cruise = (std::fabs(distance) - accel_dist) / v;
    for (const auto& [jj, d] : std::vector<std::pair<double, double>>{
             {s * j, Tj}, {0.0, v / a - Tj}, {-s * j, Tj}, {0.0, cruise}, {-s * j, Tj}, {0.0, v / a - Tj}, {s * j, Tj}}) {
      segs.emplace_back(jj, d);
    }
  };
  segs.emplace_back(0.0, 0.2);
  move(0.020);
  segs.emplace_back(0.0, 0.3);
  move(-0.030);
  segs.emplace_back(0.0, 0.3);
  std::vector<ProfilePoint> out{{0, 0, 0, 0}};
  ProfilePoint p{0, 0, 0, 0};
  for (const auto& [jj, d] : segs) {
    const long n = std::lround(d / Ts);
    for (long k = 0; k < n; ++k) {
      p.r += p.rd * Ts + p.rdd * Ts * Ts / 2 + jj * Ts * Ts * Ts / 6;
      p.rd += p.rdd * Ts + jj * Ts * Ts / 2;
      p.rdd += jj * Ts;
      p.rddd = jj;
      out.push_back(p);
    }
  }
  return out;
}

struct SmallPlant {  // as tests/rt/test_rt_setpoint.cpp: the nominal plant at rest, ZOH-discretised
  ehs::rt::DiscreteObserverModel m;
  double b;
  std::array<double, 4> z{0, 0, 0, 0};
  SmallPlant(const ehs::model::Coefficients& c, double Ts)
      : m(ehs::rt::discretise_observer(c, Ts)), b(ehs::model::beta(c, 0, 0, 0, 1.0)) {}
  void advance(double u) {
    std::array<double, 4> n{};
    for (std::size_t i = 0; i < 4; ++i) {
      n[i] = m.Gamma[i] * b * u;
      for (std::size_t j = 0; j < 4; ++j) n[i] += m.Phi[4 * i + j] * z[j];
    }
    z = n;
  }
};

enum class Stream { Exact, Fit, Shaper, Default, FitFromAway };
// Peak |y - profile| over the whole run; FitFromAway: the fit with the axis at rest 2 mm away from
// the stream at the start, so the fit's start (setpoint_shaper.hpp) closes the gap during the
// 0.2 s at rest and hands over to the fit; the peak is then over the move (from 0.2 s on).
double s_curve_error(Stream how) {
  HgesoControllerParams p;
  if (how != Stream::Default) p.reference.shaper_bandwidth_rad_s = how == Stream::Shaper ? 100.0 : INFINITY;
  HgesoBacksteppingController c(p);
  const double Ts = p.axis.sample_time_s;
  SmallPlant plant(ehs::model::derive_coefficients(p.plant), Ts);
  const auto prof = s_curve(Ts);
  if (how == Stream::FitFromAway) plant.z[0] = 0.002;
  const std::size_t from = how == Stream::FitFromAway ? 200 : 0;
  EXPECT_EQ(prof[from].r, 0.0);  // the move starts at 0.2 s
  double peak = 0.0;
  AxisOutput out;
  for (std::size_t k = 0; k < prof.size(); ++k) {
    AxisInput in{static_cast<double>(k) * Ts, plant.z[0]};
    in.setpoint_m = prof[k].r;
    if (how == Stream::Exact) {
      in.setpoint_velocity_m_s = prof[k].rd;
      in.setpoint_acceleration_m_s2 = prof[k].rdd;
      in.setpoint_jerk_m_s3 = prof[k].rddd;
    }
    EXPECT_FALSE(is_error(c.step(in, out)));
    if (k >= from) peak = std::max(peak, std::fabs(plant.z[0] - prof[k].r));
    plant.advance(out.current_mA);
  }
  return peak;
}
}  // namespace

TEST(StreamedSetpointHarden, PositionOnlySCurveThroughTheFitTracksLikeExactDerivatives) {
  const auto prof = s_curve(1e-3);
  EXPECT_NEAR(prof.back().r, -0.010, 1e-12);  // 0 -> 20 mm -> -10 mm, at rest
  EXPECT_NEAR(prof.back().rd, 0.0, 1e-12);
  const double exact = s_curve_error(Stream::Exact), fit = s_curve_error(Stream::Fit),
               shaper = s_curve_error(Stream::Shaper);
  std::printf("[ measured ] S-curve streamed at 1 kHz, peak |y - profile|: exact derivatives %.2f um, position only "
              "with the cubic fit %.2f um (%.2f x), with the shaper %.1f um\n",
              exact * 1e6, fit * 1e6, fit / exact, shaper * 1e6);
  EXPECT_LE(fit, 3.0 * exact);
  EXPECT_GT(shaper, 10.0 * exact);  // the shaper's 4/w = 40 ms lag, for contrast
  EXPECT_EQ(s_curve_error(Stream::Default), fit);  // the fit is the default
  // From an axis 2 mm away: the fit's start closes the gap while the stream is at rest (0.2 s) and
  // hands over as the move begins (SetpointShaperFit.TheStartHandsOverAsTheSCurveMoves): the same result.
  const double away = s_curve_error(Stream::FitFromAway);
  std::printf("[ measured ] S-curve with the axis 2 mm away at the start: peak |y - profile| over the move %.2f um (%.2f x "
              "exact)\n", away * 1e6, away / exact);
  EXPECT_LE(away, 3.0 * exact);
}

// The fit's start on the S-curve's stream from 2 mm away: it closes the gap while the stream is at
// rest (0.2 s) and hands over to the fit as the move begins; from the hand-over on the setpoint is
// the fit's (within 2 periods of the profile, as SetpointShaperFit.LagOnAnSCurveIsAtMostTwoSamples).
TEST(SetpointShaperFit, TheStartHandsOverAsTheSCurveMoves) {
  const double Ts = 1e-3, v_max = 0.1;
  const auto prof = s_curve(Ts);
  SetpointShaper f(INFINITY, Ts);
  f.initialise({0.002, 0, 0, 0});
  std::size_t handover = 0;
  double peak_r = 0.0;
  for (std::size_t k = 1; k < prof.size(); ++k) {
    f.advance(prof[k].r);
    if (handover == 0 && f.phase() == SetpointShaper::Phase::Fit) handover = k;
    if (handover > 0) {
      EXPECT_EQ(f.phase(), SetpointShaper::Phase::Fit);
      peak_r = std::max(peak_r, std::fabs(f.sample().r - prof[k].r));
    }
  }
  std::printf("[ measured ] the fit's start from 2 mm away on the S-curve's stream: hand-over after %zu samples, then peak "
              "|r - r_profile| %.3g um\n", handover, peak_r * 1e6);
  ASSERT_GT(handover, 0U);
  EXPECT_LT(handover, 250U);  // as the move begins (at 200, with 50 ms of jerk)
  EXPECT_LE(peak_r, 2.0 * Ts * v_max);
}

// The fit is the default on every door: the rt parameter structs, the C ABI's defaults (each
// params struct), the configuration library and the scenario loader (ehs run, Python).
TEST(StreamedSetpointHarden, TheFitIsTheDefaultOnEveryDoor) {
  EXPECT_TRUE(std::isinf(ReferenceParams{}.shaper_bandwidth_rad_s));
  EXPECT_TRUE(std::isinf(HgesoControllerParams{}.reference.shaper_bandwidth_rad_s));
  ehs_rt_params a;
  ehs_rt_default_params(&a);
  ehs_rt_backstepping_params b;
  ehs_rt_default_backstepping_params(&b, EHS_RT_BACKSTEPPING_PRINTED);
  ehs_rt_pid_params c;
  ehs_rt_default_pid_params(&c);
  ehs_rt_ladrc_params d;
  ehs_rt_default_ladrc_params(&d);
  for (const double w : {a.reference_shaper_bandwidth_rad_s, b.reference_shaper_bandwidth_rad_s,
                         c.reference_shaper_bandwidth_rad_s, d.reference_shaper_bandwidth_rad_s}) {
    EXPECT_TRUE(std::isinf(w) && w > 0) << w;
  }
  EXPECT_TRUE(std::isinf(ehs::config::parse_toml("[controller]\ntype = \"proposed\"\n").reference.shaper_bandwidth_rad_s));
  const auto s = ehs::scenario::load_scenario(std::string(EHS_SOURCE_DIR) + "/scenarios/paper/experiment_1khz.toml", {});
  EXPECT_TRUE(std::isinf(s.reference.shaper_bandwidth_rad_s));
  // The shaper is still an option, on the C ABI too.
  a.reference_shaper_bandwidth_rad_s = 100.0;
  ehs_rt_controller* h = nullptr;
  char err[256] = {0};
  ASSERT_EQ(ehs_rt_create(&a, &h, err, sizeof err), EHS_RT_OK) << err;
  ehs_rt_destroy(h);
}

// The default's lag on a smooth stream: at every sample of the S-curve the fit's setpoint is
// within what the profile covers in 2 periods (|r_fit - r| <= 2 Ts max|v|), and its velocity
// within 2 periods of the profile's acceleration (|rd_fit - rd| <= 2 Ts max|a|).
TEST(SetpointShaperFit, LagOnAnSCurveIsAtMostTwoSamples) {
  const double Ts = 1e-3, v_max = 0.1, a_max = 1.0;
  const auto prof = s_curve(Ts);
  SetpointShaper f(ReferenceParams{}.shaper_bandwidth_rad_s, Ts);
  ASSERT_TRUE(f.fit());
  f.initialise({prof[0].r, 0, 0, 0});
  double peak_r = 0.0, peak_rd = 0.0;
  for (std::size_t k = 1; k < prof.size(); ++k) {
    f.advance(prof[k].r);
    peak_r = std::max(peak_r, std::fabs(f.sample().r - prof[k].r));
    peak_rd = std::max(peak_rd, std::fabs(f.sample().rd - prof[k].rd));
  }
  std::printf("[ measured ] the fit on the S-curve: peak |r_fit - r| %.3g um (%.3g periods at v_max), peak |rd_fit - "
              "rd| %.3g mm/s (%.3g periods at a_max)\n",
              peak_r * 1e6, peak_r / (v_max * Ts), peak_rd * 1e3, peak_rd / (a_max * Ts));
  EXPECT_LE(peak_r, 2.0 * Ts * v_max);
  EXPECT_LE(peak_rd, 2.0 * Ts * a_max);
  // The shaper at 100 rad/s, for contrast: 4/w = 40 periods behind during the cruise.
  SetpointShaper sh(100.0, Ts);
  sh.initialise({prof[0].r, 0, 0, 0});
  double shaper_r = 0.0;
  for (std::size_t k = 1; k < prof.size(); ++k) {
    sh.advance(prof[k].r);
    shaper_r = std::max(shaper_r, std::fabs(sh.sample().r - prof[k].r));
  }
  EXPECT_GT(shaper_r, 20.0 * Ts * v_max);
}

// The fit is exact on a cubic stream: its setpoint and derivatives at the newest sample, once
// its start (setpoint_shaper.hpp) has handed over (the shaper of the start lags the cubic).
TEST(SetpointShaperFit, ExactOnACubic) {
  const double Ts = 1e-3;
  SetpointShaper f(INFINITY, Ts);
  auto cubic = [](double t) { return ReferenceSample{0.01 + 0.1 * t + 0.5 * t * t + 20.0 * t * t * t / 6.0,
                                                      0.1 + t + 10.0 * t * t, 1.0 + 20.0 * t, 20.0}; };
  f.initialise(cubic(0.0));
  int k = 0;
  while (f.phase() != SetpointShaper::Phase::Fit && k < 1000) {
    ++k;
    f.advance(cubic(k * Ts).r);
  }
  ASSERT_EQ(f.phase(), SetpointShaper::Phase::Fit) << "no hand-over in 1000 samples";
  for (const int k0 = k; k <= k0 + 20; ++k) {
    if (k > k0) f.advance(cubic(k * Ts).r);
    const ReferenceSample a = f.sample(), e = cubic(k * Ts);
    EXPECT_NEAR(a.r, e.r, 1e-12);
    EXPECT_NEAR(a.rd, e.rd, 1e-8);
    EXPECT_NEAR(a.rdd, e.rdd, 1e-4);
    EXPECT_NEAR(a.rddd, e.rddd, 1e-1);
  }
  EXPECT_THROW(SetpointShaper(0.0, Ts), std::invalid_argument);
}

// SPDX-License-Identifier: BSD-3-Clause
// The one sampled-controller frame (sampled_controller.hpp): the status precedence of
// axis_controller.hpp and the diagnostics, checked for every controller of the core.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"

using namespace ehs::rt;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Named {
  std::string name;
  std::function<std::unique_ptr<AxisController>(const AxisSettings&)> make;
};

std::vector<Named> every_controller() {
  return {
      {"proposed",
       [](const AxisSettings& a) {
         HgesoControllerParams p;
         p.axis = a;
         return std::make_unique<HgesoBacksteppingController>(p);
       }},
      {"backstepping_sensor",
       [](const AxisSettings& a) {
         ConventionalBacksteppingParams p;
         p.axis = a;
         return std::make_unique<ConventionalBackstepping>(p);
       }},
      {"backstepping_observer",
       [](const AxisSettings& a) {
         ConventionalBacksteppingParams p;
         p.axis = a;
         p.pressure_source = PressureSource::Observer;
         return std::make_unique<ConventionalBackstepping>(p);
       }},
      {"pid",
       [](const AxisSettings& a) {
         PidControllerParams p;
         p.axis = a;
         return std::make_unique<PidController>(p);
       }},
      {"ladrc1",
       [](const AxisSettings& a) {
         LadrcControllerParams p;
         p.axis = a;
         return std::make_unique<LadrcController>(p);
       }},
      {"ladrc3",
       [](const AxisSettings& a) {
         LadrcControllerParams p;
         p.axis = a;
         p.ladrc.order = 3;
         return std::make_unique<LadrcController>(p);
       }},
  };
}

AxisInput sample(double t, double y) { return {t, y, 1.0e6}; }  // a finite pressure for (72)'s sensor

}  // namespace

TEST(StatusPrecedence, CombineStatusIsTheDocumentedOrder) {
  EXPECT_EQ(combine_status(Status::Ok, Status::Ok), Status::Ok);
  EXPECT_EQ(combine_status(Status::Ok, Status::Saturated), Status::Saturated);
  EXPECT_EQ(combine_status(Status::Recovered, Status::Ok), Status::Recovered);
  EXPECT_EQ(combine_status(Status::Recovered, Status::Saturated), Status::Recovered);
  EXPECT_EQ(combine_status(Status::Recovered, Status::NonFiniteCommand), Status::NonFiniteCommand);
  EXPECT_EQ(combine_status(Status::Ok, Status::NonFiniteCommand), Status::NonFiniteCommand);
}

// Every controller, with a rated current so small that every command is clipped (0.1 mA: still a
// plausible valve opening plant.kv * rated current >= 1 um, ehs/rt/plausibility.hpp):
// Saturated; a rejected sample keeps its own status; the next good one is Recovered although
// clipped (Recovered over Saturated); then Saturated again. The same for each rejection kind.
TEST(StatusPrecedence, SameForEveryController) {
  AxisSettings a;
  a.rated_current_mA = 0.1;
  for (const auto& c : every_controller()) {
    SCOPED_TRACE(c.name);
    auto ctl = c.make(a);
    if (c.name == "ladrc3") {
      // Its default b0 (the 3rd-order model gain) makes its first commands ~1e-4 mA at 5 mm, below
      // any plausible rated current: with b0 1e4 times smaller it clips as the others do.
      LadrcControllerParams p;
      p.axis = a;
      p.ladrc.order = 3;
      p.ladrc.b0 = 1e-4 * ladrc_default_b0(ehs::model::derive_coefficients(p.plant), 3);
      ctl = std::make_unique<LadrcController>(p);
    }
    AxisOutput out;
    double t = 0.0;
    const double y = 0.005;  // 5 mm off the reference: a large command
    EXPECT_EQ(ctl->step(sample(t, y), out), Status::Saturated);
    EXPECT_EQ(std::fabs(out.current_mA), a.rated_current_mA);
    struct Bad {
      AxisInput in;
      Status expected;
    };
    for (int kind = 0; kind < 3; ++kind) {
      t += 1e-3;
      const Bad bad[] = {{sample(t, kNaN), Status::NonFinitePosition},
                         {sample(t, 0.05), Status::OutOfStroke},
                         {sample(t - 1e-3, y), Status::TimeNotAdvancing}};
      EXPECT_EQ(ctl->step(bad[kind].in, out), bad[kind].expected);
      EXPECT_EQ(out.status, bad[kind].expected);
      t += 1e-3;
      EXPECT_EQ(ctl->step(sample(t, y), out), Status::Recovered);
      EXPECT_EQ(std::fabs(out.current_mA), a.rated_current_mA);  // clipped, reported as Recovered
      t += 1e-3;
      EXPECT_EQ(ctl->step(sample(t, y), out), Status::Saturated);
    }
  }
}

// NonFiniteCommand takes precedence over Recovered. Only the PID can be given finite settings
// whose command is NaN (kp e = +inf and kff r' = -inf); the frame is the same for all.
TEST(StatusPrecedence, NonFiniteCommandOverRecovered) {
  PidControllerParams p;
  p.pid.kp = 1e308;
  p.pid.velocity_feedforward = -1e308;
  p.reference.amplitude_m = 1e10;  // finite, absurd: r and r' ~ 1e10 near t = 0
  p.reference.phase_rad = 0.7;
  PidController c(p);
  AxisOutput out;
  EXPECT_EQ(c.step({0.0, -0.01}, out), Status::NonFiniteCommand);
  EXPECT_EQ(out.current_mA, 0.0);  // the held (last good) current: none yet
  EXPECT_EQ(c.step({1e-3, kNaN}, out), Status::NonFinitePosition);
  EXPECT_EQ(c.step({2e-3, -0.01}, out), Status::NonFiniteCommand);
  EXPECT_TRUE(std::isfinite(out.current_mA));
}

TEST(Diagnostics, NamedWithUnitsAndFilledForEveryController) {
  for (const auto& c : every_controller()) {
    SCOPED_TRACE(c.name);
    auto ctl = c.make(AxisSettings{});
    const auto info = ctl->diagnostics();
    ASSERT_GE(info.size(), 1u);
    ASSERT_LE(info.size(), kMaxDiagnostics);
    std::set<std::string> names;
    for (const auto& d : info) {
      EXPECT_FALSE(d.name.empty());
      EXPECT_FALSE(d.unit.empty());
      EXPECT_FALSE(d.meaning.empty());
      names.insert(std::string(d.name));
    }
    EXPECT_EQ(names.size(), info.size()) << "names must be unique";
    AxisOutput out;
    for (int k = 0; k < 50; ++k) {
      ctl->step(sample(k * 1e-3, 0.001), out);
      for (std::size_t i = 0; i < kMaxDiagnostics; ++i) {
        EXPECT_TRUE(std::isfinite(out.diagnostics[i]));
        if (i >= info.size()) {
          EXPECT_EQ(out.diagnostics[i], 0.0);
        }
      }
      for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(out.z_hat[i], out.diagnostics[i]);
    }
  }
}

// Each diagnostic is what its name says.
TEST(Diagnostics, ValuesMeanWhatTheNamesSay) {
  {
    HgesoBacksteppingController c{HgesoControllerParams{}};
    AxisOutput out;
    for (int k = 0; k < 20; ++k) c.step({k * 1e-3, 0.001}, out);
    ASSERT_EQ(c.diagnostics()[0].name, "z1_hat");
    ASSERT_EQ(c.diagnostics()[4].name, "k_d");
    for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(out.diagnostics[i], c.observer().state()[i]);
    EXPECT_EQ(out.diagnostics[4], out.k_d);
    EXPECT_GT(out.k_d, 0.0);
    c.step({0.1, kNaN}, out);
    EXPECT_EQ(out.diagnostics[4], 0.0);  // no law evaluated on a rejected sample
  }
  {
    ConventionalBacksteppingParams p;
    ConventionalBackstepping c(p);
    AxisOutput out;
    c.step({0.0, 0.001, 2.5e6}, out);
    c.step({1e-3, 0.002, 2.5e6}, out);
    ASSERT_EQ(c.diagnostics()[2].name, "x3_used");
    EXPECT_EQ(out.diagnostics[0], 0.002);
    EXPECT_DOUBLE_EQ(out.diagnostics[1], 1.0);  // (2 mm - 1 mm) / 1 ms, unfiltered
    EXPECT_EQ(out.diagnostics[2], 2.5e6);
  }
  {
    PidController c{PidControllerParams{}};
    AxisOutput out;
    c.step({0.0, 0.003}, out);
    EXPECT_EQ(c.diagnostics()[0].name, "y");
    EXPECT_EQ(out.diagnostics[0], 0.003);
  }
  {
    LadrcControllerParams p;
    p.ladrc.order = 2;
    LadrcController c(p);
    AxisOutput out;
    for (int k = 0; k < 20; ++k) c.step({k * 1e-3, 0.001}, out);
    ASSERT_EQ(c.diagnostics().size(), 3u);
    EXPECT_EQ(c.diagnostics()[2].name, "f_hat");
    EXPECT_EQ(c.diagnostics()[2].unit, "m/s^2");
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(out.diagnostics[i], c.observer().state()[i]);
  }
}

// ---------------------------------------------------------------------------------------------
// Hardening of the core, for every controller.

// One time stamp of 1e9 (or 1e300, or NaN) in a normal stream is rejected by name and costs one
// sample; every output field stays finite, reference_m included.
TEST(RtHardening, TimeGlitchCostsOneSampleAndOutputsStayFinite) {
  for (const auto& c : every_controller()) {
    SCOPED_TRACE(c.name);
    auto ctl = c.make(AxisSettings{});
    AxisOutput out;
    auto all_finite = [&] {
      bool ok = std::isfinite(out.current_mA) && std::isfinite(out.reference_m) && std::isfinite(out.k_d);
      for (double d : out.diagnostics) ok = ok && std::isfinite(d);
      for (double z : out.z_hat) ok = ok && std::isfinite(z);
      return ok;
    };
    int k = 0;
    for (; k < 100; ++k) {
      EXPECT_FALSE(is_error(ctl->step(sample(k * 1e-3, 0.001), out)));
      EXPECT_TRUE(all_finite());
    }
    for (double glitch : {1e9, 1e300, std::numeric_limits<double>::infinity(), kNaN}) {
      const Status s = ctl->step(sample(glitch, 0.001), out);
      EXPECT_EQ(s, std::isfinite(glitch) ? Status::TimeJump : Status::TimeNotAdvancing);
      EXPECT_TRUE(all_finite()) << glitch;
      ++k;  // the glitch took the place of sample k
      EXPECT_EQ(ctl->step(sample(++k * 1e-3, 0.001), out), Status::Recovered);
      EXPECT_TRUE(all_finite());
      for (int j = 0; j < 10; ++j) {
        EXPECT_FALSE(is_error(ctl->step(sample(++k * 1e-3, 0.001), out)));
        EXPECT_TRUE(all_finite());
      }
    }
  }
}

// A first sample at a huge time stamp: the built-in sine is NaN there, yet every output is finite;
// when the host's clock then starts from 0 it is adopted after reinit_after_faults + 1 samples.
TEST(RtHardening, HugeFirstTimeStampNeverGivesNaNAndIsNotALockOut) {
  for (const auto& c : every_controller()) {
    SCOPED_TRACE(c.name);
    AxisSettings a;
    auto ctl = c.make(a);
    AxisOutput out;
    ctl->step(sample(1e308, 0.001), out);
    EXPECT_TRUE(std::isfinite(out.current_mA));
    EXPECT_TRUE(std::isfinite(out.reference_m));
    int k = 0;
    for (; k <= a.reinit_after_faults; ++k) {
      EXPECT_EQ(ctl->step(sample(k * 1e-3, 0.001), out), Status::TimeNotAdvancing);
      EXPECT_TRUE(std::isfinite(out.reference_m));
    }
    EXPECT_EQ(ctl->step(sample(k * 1e-3, 0.001), out), Status::Recovered);
    EXPECT_FALSE(is_error(ctl->step(sample(++k * 1e-3, 0.001), out)));
  }
}

// Individually valid but jointly absurd settings are refused at setup, naming the field.
TEST(RtHardening, ImplausibleSettingsAreRefusedByName) {
  auto msg = [](auto mutate) {
    HgesoControllerParams p;
    mutate(p);
    return p.validate();
  };
  EXPECT_NE(msg([](HgesoControllerParams& p) { p.axis.sample_time_s = 1e-300; }).find("axis.sample_time_s"),
            std::string::npos);
  EXPECT_NE(msg([](HgesoControllerParams& p) { p.axis.sample_time_s = 5.0; }).find("axis.sample_time_s"),
            std::string::npos);
  const std::string m = msg([](HgesoControllerParams& p) { p.plant.m_kg = 1e-300; });
  EXPECT_NE(m.find("plant.m,"), std::string::npos) << m;  // the scenario key, as every message of the core
  const std::string b = msg([](HgesoControllerParams& p) { p.plant.beta_e_Pa = 1e308; });
  EXPECT_NE(b.find("plant.beta_e"), std::string::npos) << b;
  // The baselines that use the plant model refuse it too.
  ConventionalBacksteppingParams bp;
  bp.plant.beta_e_Pa = 1e308;
  EXPECT_NE(bp.validate().find("plant.beta_e"), std::string::npos);
  LadrcControllerParams lp;
  lp.plant.m_kg = 1e-300;
  EXPECT_NE(lp.validate().find("plant.m,"), std::string::npos);
  PidControllerParams pp;
  pp.axis.sample_time_s = 1e-300;
  EXPECT_NE(pp.validate().find("axis.sample_time_s"), std::string::npos);
}

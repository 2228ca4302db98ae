// SPDX-License-Identifier: BSD-3-Clause
// Streamed setpoint, setpoint shaper, bumpless enable and timing faults of the one frame
// (sampled_controller.hpp), on a closed loop with a small plant model: the nominal plant
// linearised at rest, exactly discretised (the observer's ZOH model with d = 0).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <memory>
#include <vector>

#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"
#include "ehs/rt/setpoint_shaper.hpp"

using namespace ehs;
using namespace ehs::rt;

namespace {

struct LinearPlant {
  DiscreteObserverModel m;
  double b;
  std::array<double, 4> z{0, 0, 0, 0};
  LinearPlant(const model::Coefficients& c, double Ts)
      : m(discretise_observer(c, Ts)), b(model::beta(c, 0, 0, 0, 1.0)) {}
  void advance(double u) {
    std::array<double, 4> n{};
    for (std::size_t i = 0; i < 4; ++i) {
      n[i] = m.Gamma[i] * b * u;
      for (std::size_t j = 0; j < 4; ++j) n[i] += m.Phi[4 * i + j] * z[j];
    }
    z = n;
  }
};

const model::Coefficients kC = model::derive_coefficients(model::PlantParams{});

/// A smooth point-to-point position profile (0 -> 10 mm in 0.5 s, cosine blend) from t = 0.2 s.
double profile(double t) {
  if (t < 0.2) return 0.0;
  if (t > 0.7) return 0.01;
  return 0.005 * (1.0 - std::cos(M_PI * (t - 0.2) / 0.5));
}

}  // namespace

// The shaper is w^4/(s + w)^4 exactly discretised: its step response and derivatives equal the
// closed form of the built-in smoothed step (reference.hpp) at every sample.
TEST(SetpointShaper, StepResponseIsTheClosedFormPrefilter) {
  const double w = 80.0, Ts = 1e-3;
  SetpointShaper sh(w, Ts);
  sh.initialise({0, 0, 0, 0});
  ReferenceParams rp;
  rp.kind = ReferenceKind::SmoothedStep;
  rp.amplitude_m = 0.01;
  rp.filter_bandwidth_rad_s = w;
  const Reference ref(rp);
  for (int k = 1; k <= 300; ++k) {
    sh.advance(0.01);
    const ReferenceSample a = sh.sample(), e = ref.at(k * Ts);
    EXPECT_NEAR(a.r, e.r, 1e-12);
    EXPECT_NEAR(a.rd, e.rd, 1e-10);
    EXPECT_NEAR(a.rdd, e.rdd, 1e-8);
    EXPECT_NEAR(a.rddd, e.rddd, 1e-6 * (1.0 + std::fabs(e.rddd)));
  }
  EXPECT_THROW(SetpointShaper(0.0, Ts), std::invalid_argument);
}

// A position-only stream: the proposed controller follows the shaped setpoint; reference_m is the
// shaped setpoint; the error to the shaped setpoint stays small. Streaming a setpoint with all its
// derivatives uses them as given.
TEST(StreamedSetpoint, PositionOnlyIsShapedAndTracked) {
  HgesoControllerParams p;
  p.reference.shaper_bandwidth_rad_s = 100.0;
  HgesoBacksteppingController c(p);
  LinearPlant plant(kC, 1e-3);
  AxisOutput out;
  double peak = 0.0, lag_peak = 0.0;
  for (int k = 0; k <= 1500; ++k) {
    const double t = k * 1e-3;
    AxisInput in{t, plant.z[0]};
    in.setpoint_m = profile(t);
    EXPECT_FALSE(is_error(c.step(in, out)));
    peak = std::max(peak, std::fabs(plant.z[0] - out.reference_m));
    lag_peak = std::max(lag_peak, std::fabs(out.reference_m - in.setpoint_m));
    plant.advance(out.current_mA);
  }
  std::printf("[ measured ] streamed 10 mm move: peak |y - shaped| %.2f um, shaper lag peak %.1f um, final %.4f mm\n",
              peak * 1e6, lag_peak * 1e6, plant.z[0] * 1e3);
  EXPECT_LT(peak, 20e-6);
  EXPECT_NEAR(plant.z[0], 0.01, 5e-6);
  EXPECT_GT(lag_peak, 1e-4);  // the shaper lags a 0.5 s move (4/w = 40 ms)

  // All derivatives given: used as they are.
  HgesoBacksteppingController d(p);
  AxisInput in{0.0, 0.0};
  in.setpoint_m = 0.001;
  in.setpoint_velocity_m_s = 0.0;
  in.setpoint_acceleration_m_s2 = 0.0;
  in.setpoint_jerk_m_s3 = 0.0;
  d.step(in, out);
  EXPECT_EQ(out.reference_m, 0.001);
}

namespace {
std::vector<std::pair<const char*, std::function<std::unique_ptr<AxisController>()>>> controllers() {
  // With the shaper (reference.shaper_bandwidth_rad_s finite): the stream's gap to the held
  // position is closed smoothly; the fit, the default, is for a smooth stream and closes it as a
  // step (EnableDisable.TheFitClosesTheGapAsAStep).
  constexpr double kShaper_rad_s = 100.0;
  return {{"proposed",
           [] {
             HgesoControllerParams p;
             p.reference.shaper_bandwidth_rad_s = kShaper_rad_s;
             return std::make_unique<HgesoBacksteppingController>(p);
           }},
          {"backstepping_observer",
           [] {
             ConventionalBacksteppingParams p;
             p = tuned_1khz_variant(p);
             p.reference.shaper_bandwidth_rad_s = kShaper_rad_s;
             p.pressure_source = PressureSource::Observer;
             p.observer.bandwidth_rad_s = 1000.0;
             p.gains.k1b = 400.0;
             p.gains.k2b = 700.0;
             return std::make_unique<ConventionalBackstepping>(p);
           }},
          {"pid",
           [] {
             PidControllerParams p;
             p.reference.shaper_bandwidth_rad_s = kShaper_rad_s;
             return std::make_unique<PidController>(p);
           }},
          {"ladrc", [] {
             LadrcControllerParams p;
             p.reference.shaper_bandwidth_rad_s = kShaper_rad_s;
             return std::make_unique<LadrcController>(p);
           }}};
}
}  // namespace

// Bumpless enable (with the shaper): disabled, the output is 0 (status Disabled) and the observer keeps tracking;
// at enable the command's change is no larger than the largest change of one normal sample.
TEST(EnableDisable, BumplessForEveryController) {
  for (const auto& [name, make] : controllers()) {
    SCOPED_TRACE(name);
    auto c = make();
    LinearPlant plant(kC, 1e-3);
    AxisOutput out;
    double u_prev = 0.0, max_normal_du = 0.0, du_at_enable = 0.0, max_du_after = 0.0;
    const int disable_at = 300, enable_at = 500;  // disabled in the middle of the move
    for (int k = 0; k <= 2000; ++k) {
      const double t = k * 1e-3;
      AxisInput in{t, plant.z[0], 0.0};
      in.setpoint_m = profile(t);
      in.enabled = !(k >= disable_at && k < enable_at);
      const Status s = c->step(in, out);
      if (!in.enabled) {
        EXPECT_EQ(s, Status::Disabled);
        EXPECT_EQ(out.current_mA, 0.0);
      }
      const double du = std::fabs(out.current_mA - u_prev);
      if (k > 100 && k < disable_at) max_normal_du = std::max(max_normal_du, du);
      if (k == enable_at) du_at_enable = du;
      if (k > enable_at && k <= enable_at + 5) max_du_after = std::max(max_du_after, du);
      u_prev = out.current_mA;
      plant.advance(out.current_mA);
    }
    std::printf("[ measured ] %s: max normal |du| %.4f mA, |du| at enable %.4f mA, max |du| over the next 5 samples %.4f mA\n", name,
                max_normal_du, du_at_enable, max_du_after);
    EXPECT_LE(du_at_enable, max_normal_du);
    // Afterwards the shaped setpoint moves from the axis to the stream (4 mm away): that is
    // motion, not a bump; it stays far from a jump to the limit.
    EXPECT_LE(max_du_after, 1.0);
    EXPECT_NEAR(plant.z[0], 0.01, 2e-4);  // it tracked again after enabling
  }
}

// The default, the cubic fit, at the same enable in the middle of the move: the enable sample is
// bumpless (the decay from 0), but the fit turns the 4 mm gap between the held position and the
// stream into a step, spread over its 8-sample window: the command goes to the current limit for
// a few samples (measured, printed), then the axis tracks again. docs/realtime-core.md says so.
TEST(EnableDisable, TheFitClosesTheGapAsAStep) {
  HgesoControllerParams p;
  ASSERT_TRUE(std::isinf(p.reference.shaper_bandwidth_rad_s));
  HgesoBacksteppingController c(p);
  LinearPlant plant(kC, 1e-3);
  AxisOutput out;
  double u_prev = 0.0, max_normal_du = 0.0, du_at_enable = 0.0, max_du_after = 0.0;
  const int disable_at = 300, enable_at = 500;
  for (int k = 0; k <= 2000; ++k) {
    AxisInput in{k * 1e-3, plant.z[0], 0.0};
    in.setpoint_m = profile(k * 1e-3);
    in.enabled = !(k >= disable_at && k < enable_at);
    (void)c.step(in, out);
    const double du = std::fabs(out.current_mA - u_prev);
    if (k > 100 && k < disable_at) max_normal_du = std::max(max_normal_du, du);
    if (k == enable_at) du_at_enable = du;
    if (k > enable_at && k <= enable_at + 5) max_du_after = std::max(max_du_after, du);
    u_prev = out.current_mA;
    plant.advance(out.current_mA);
  }
  std::printf("[ measured ] the fit: max normal |du| %.4f mA, |du| at enable %.4f mA, max |du| over the next 5 samples "
              "%.4f mA\n", max_normal_du, du_at_enable, max_du_after);
  EXPECT_LE(du_at_enable, max_normal_du);
  EXPECT_GT(max_du_after, 1.0);  // the step, unlike the shaper
  EXPECT_NEAR(plant.z[0], 0.01, 2e-4);
}

// Timing faults on a closed loop: every 50th sample dropped (the DAC holds the last command), and
// a burst of 5 dropped samples. The late samples are named (LateSample), the observers propagate
// over the actual interval, and the loop stays bounded, close to the undisturbed one.
TEST(TimingFaults, DroppedSamplesAndABurstKeepTheLoopBounded) {
  for (const auto& [name, make] : controllers()) {
    SCOPED_TRACE(name);
    double peak[2] = {0.0, 0.0};  // |y - setpoint used| after the first 0.1 s
    int late = 0, early = 0;
    for (int faulty = 0; faulty < 2; ++faulty) {
      auto c = make();
      LinearPlant plant(kC, 1e-3);
      AxisOutput out;
      for (int k = 0; k <= 2000; ++k) {
        const double t = k * 1e-3;
        const bool dropped = faulty && ((k % 50 == 25) || (k >= 1000 && k < 1005));
        const bool early_sample = faulty && k == 1500;
        if (!dropped) {
          AxisInput in{early_sample ? t - 0.6e-3 : t, plant.z[0], 0.0};
          in.setpoint_m = profile(t);
          const Status s = c->step(in, out);
          EXPECT_FALSE(is_error(s));
          if (s == Status::LateSample) ++late;
          if (s == Status::EarlySample) ++early;
          EXPECT_TRUE(std::isfinite(out.current_mA));
          if (k > 100) peak[faulty] = std::max(peak[faulty], std::fabs(plant.z[0] - out.reference_m));
        }
        plant.advance(out.current_mA);  // a dropped sample: the DAC holds the last command
      }
    }
    std::printf("[ measured ] %s: peak error %.1f um undisturbed, %.1f um with drops (%d late, %d early)\n", name,
                peak[0] * 1e6, peak[1] * 1e6, late, early);
    EXPECT_GE(late, 40);  // 2000/50 single drops + the burst
    EXPECT_EQ(early, 1);
    EXPECT_LT(peak[1], 3.0 * peak[0] + 20e-6);
  }
}

// Streaming the built-in sine with its exact derivatives gives the same loop as the built-in
// reference for every law evaluated at the sample (bit-identical), and for the proposed law
// (evaluated half a period ahead: a cubic extrapolation instead of the sine there) the same
// steady peak error to a fraction of a micrometre.
TEST(StreamedSetpoint, ExactSineStreamMatchesTheBuiltInReference) {
  ReferenceParams rp;
  rp.amplitude_m = 0.02;
  rp.frequency_Hz = 2.0;
  const Reference sine(rp);
  auto run = [&](AxisController& c, bool streamed) {
    LinearPlant plant(kC, 1e-3);
    AxisOutput out;
    double peak = 0.0;
    std::vector<double> u;
    for (int k = 0; k <= 2000; ++k) {
      const double t = k * 1e-3;
      AxisInput in{t, plant.z[0], 0.0};
      if (streamed) {
        const ReferenceSample r = sine.at(t);
        in.setpoint_m = r.r;
        in.setpoint_velocity_m_s = r.rd;
        in.setpoint_acceleration_m_s2 = r.rdd;
        in.setpoint_jerk_m_s3 = r.rddd;
      }
      c.step(in, out);
      u.push_back(out.current_mA);
      if (k >= 1000) peak = std::max(peak, std::fabs(plant.z[0] - sine.at(t).r));
      plant.advance(out.current_mA);
    }
    return std::make_pair(peak, u);
  };
  HgesoControllerParams hp;
  hp.reference = rp;
  HgesoBacksteppingController a(hp), b(hp);
  const auto built_in = run(a, false), streamed = run(b, true);
  std::printf("[ measured ] proposed, 2 Hz sine: steady peak %.4f um built-in, %.4f um streamed\n",
              built_in.first * 1e6, streamed.first * 1e6);
  EXPECT_NEAR(streamed.first, built_in.first, 0.05e-6);
  LadrcControllerParams lp;
  lp.reference = rp;
  LadrcController la(lp), lb(lp);
  EXPECT_EQ(run(la, false).second, run(lb, true).second);  // bit-identical commands
}

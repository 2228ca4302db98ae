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
  // position is closed smoothly; the fit, the default, through its start
  // (EnableDisable.TheFitStartsFromTheHeldPositionSmoothly).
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

namespace {
struct EnableRun {
  double max_normal_du = 0.0, du_at_enable = 0.0, max_du_after = 0.0, gap_m = 0.0, final_m = 0.0;
};
// Disabled from 0.3 s to 0.5 s in the middle of the move (the held position about 4 mm behind the
// stream at the enable), then the largest command change per sample over the 300 samples after
// the enable (the whole transition of the fit's start, and its hand-over).
EnableRun enable_mid_move(double shaper_bandwidth_rad_s) {
  HgesoControllerParams p;
  p.reference.shaper_bandwidth_rad_s = shaper_bandwidth_rad_s;
  HgesoBacksteppingController c(p);
  LinearPlant plant(kC, 1e-3);
  AxisOutput out;
  EnableRun e;
  double u_prev = 0.0;
  const int disable_at = 300, enable_at = 500;
  for (int k = 0; k <= 2000; ++k) {
    AxisInput in{k * 1e-3, plant.z[0], 0.0};
    in.setpoint_m = profile(k * 1e-3);
    in.enabled = !(k >= disable_at && k < enable_at);
    EXPECT_FALSE(is_error(c.step(in, out)));
    EXPECT_TRUE(std::isfinite(out.current_mA) && std::isfinite(out.reference_m));
    const double du = std::fabs(out.current_mA - u_prev);
    if (k > 100 && k < disable_at) e.max_normal_du = std::max(e.max_normal_du, du);
    if (k == enable_at) {
      e.du_at_enable = du;
      e.gap_m = in.setpoint_m - plant.z[0];
    }
    if (k > enable_at && k <= enable_at + 300) e.max_du_after = std::max(e.max_du_after, du);
    u_prev = out.current_mA;
    plant.advance(out.current_mA);
  }
  e.final_m = plant.z[0];
  return e;
}
}  // namespace

// The default, the cubic fit, at the same enable in the middle of the move: the setpoint starts
// at the held position and moves to the stream through the fit's start (setpoint_shaper.hpp:
// the shaper at kTransitionBandwidth_rad_s, then a decaying offset on the fit, then the fit).
// The largest command change per sample after the enable stays within 1 mA (the fit alone
// closed the 4 mm gap as a step and went to the 50 mA limit), close to the shaper's at 100 rad/s.
TEST(EnableDisable, TheFitStartsFromTheHeldPositionSmoothly) {
  ASSERT_TRUE(std::isinf(HgesoControllerParams{}.reference.shaper_bandwidth_rad_s));
  const EnableRun fit = enable_mid_move(INFINITY), shaper = enable_mid_move(100.0);
  std::printf("[ measured ] enable mid-move, gap %.2f mm: max |du| per sample over the 300 samples after: the fit %.4f mA, "
              "the shaper (100 rad/s) %.4f mA; max normal |du| %.4f mA\n",
              fit.gap_m * 1e3, fit.max_du_after, shaper.max_du_after, fit.max_normal_du);
  EXPECT_GT(fit.gap_m, 3.5e-3);  // the case: the stream 4 mm ahead of the held axis
  EXPECT_LE(fit.du_at_enable, fit.max_normal_du);
  EXPECT_LE(fit.max_du_after, 1.0);
  EXPECT_LE(fit.max_du_after, 1.5 * shaper.max_du_after);
  EXPECT_NEAR(fit.final_m, 0.01, 2e-4);
}

// The fit's start hands over: from a start 4 mm behind a moving stream (a 0 -> 10 mm cosine move
// over 1 s), the phases go Shaping (the first kFitSamples - 1 samples), Blending, Fit; the
// hand-over is no step, and from then on the fit's lag is at
// most 2 samples while the stream still moves (|r - u| <= 2 Ts max|v|, |rd - u'| <= 2 Ts max|a|).
TEST(SetpointShaper, TheFitsStartHandsOverToTheFitWithItsLag) {
  const double Ts = 1e-3, T = 1.0, D = 0.01;
  auto u = [&](double t) { return t < 0 ? 0.0 : t > T ? D : 0.5 * D * (1.0 - std::cos(M_PI * t / T)); };
  auto ud = [&](double t) { return t < 0 || t > T ? 0.0 : 0.5 * D * M_PI / T * std::sin(M_PI * t / T); };
  const double v_max = 0.5 * D * M_PI / T, a_max = 0.5 * D * (M_PI / T) * (M_PI / T);
  SetpointShaper f(INFINITY, Ts);
  const double t0 = 0.3;
  f.initialise({u(t0) - 0.004, 0.0, 0.0, 0.0});
  EXPECT_EQ(f.phase(), SetpointShaper::Phase::Shaping);
  int handover = -1;
  double lag_r = 0.0, lag_rd = 0.0, jump = 0.0;
  ReferenceSample prev = f.sample();
  for (int k = 1; k <= 700; ++k) {
    const double t = t0 + k * Ts;
    f.advance(u(t));
    const ReferenceSample r = f.sample();
    ASSERT_TRUE(std::isfinite(r.r) && std::isfinite(r.rd) && std::isfinite(r.rdd) && std::isfinite(r.rddd));
    if (k < static_cast<int>(SetpointShaper::kFitSamples)) {
      EXPECT_EQ(f.phase(), SetpointShaper::Phase::Shaping) << k;
    }
    if (k == static_cast<int>(SetpointShaper::kFitSamples)) {
      EXPECT_EQ(f.phase(), SetpointShaper::Phase::Blending);
    }
    if (handover < 0 && f.phase() == SetpointShaper::Phase::Fit) {
      handover = k;
      // No step at the hand-over: the setpoint's change over this sample is the stream's, within
      // what the stream covers in 2 periods.
      jump = std::fabs((r.r - prev.r) - (u(t) - u(t - Ts)));
    }
    if (handover > 0 && f.phase() == SetpointShaper::Phase::Fit) {
      EXPECT_EQ(f.phase(), SetpointShaper::Phase::Fit);
      lag_r = std::max(lag_r, std::fabs(r.r - u(t)));
      lag_rd = std::max(lag_rd, std::fabs(r.rd - ud(t)));
    }
    prev = r;
  }
  std::printf("[ measured ] the fit's start, 4 mm behind a moving stream: hand-over after %d samples; then peak |r - u| "
              "%.3g um (%.3g periods at v_max), peak |rd - u'| %.3g mm/s; change at the hand-over beyond the stream's %.3g um\n",
              handover, lag_r * 1e6, lag_r / (v_max * Ts), lag_rd * 1e3, jump * 1e6);
  ASSERT_GT(handover, 0);
  EXPECT_LT(handover, 400);  // while the stream still moves (it stops 700 samples after the start)
  EXPECT_LE(lag_r, 2.0 * Ts * v_max);
  EXPECT_LE(lag_rd, 2.0 * Ts * a_max);
  EXPECT_LE(jump, 2.0 * Ts * v_max);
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

// SPDX-License-Identifier: BSD-3-Clause
// A jerk-limited point-to-point move on the emulated experiment: 0 -> 20 mm -> -10 mm, the
// setpoint (position, velocity, acceleration, jerk) streamed at 1 kHz into the proposed
// controller (defaults: Ts 1 ms, omega_o 2000 rad/s, kappa 0.5, lead 0.5) on the sampled-data
// simulator with the plant of scenarios/paper/experiment_1khz.toml: the docs/paper-deviations.md
// item 5 uncertainty, friction (33), F_L = 1000 N, 12-bit position ADC over +-43 mm (21 um LSB).
//
// The profile generator below is the user's motion planner, not part of the core: a 7-segment
// jerk-limited (S-curve) rest-to-rest move, limits
//   |v| <= 0.1 m/s,  |a| <= 1 m/s^2,  |j| <= 20 m/s^3
// (the 20 mm move: 0.05 s jerk phases, 0.05 s cruise at 0.1 m/s; the 30 mm move: 0.15 s cruise).
// Schedule: at rest 0.2 s, move 1, dwell 0.6 s, move 2, dwell 0.6 s.
//
// Asserted (measured values in parentheses, `build/bin/ehs_tests --gtest_filter=RtP2p.*`; error
// = true position x1 - profile position):
//   start-up, at rest under the load applied at t = 0 (first 0.15 s)   <= 150 um  (116.9 um at 3 ms)
//   peak |error| from then on, both moves and dwells                   <= 50 um   (33.2 um)
//   peak |error| while cruising at 0.1 m/s (both moves)                <= 25 um   (13.0 um)
//   settling time to +-20 um (~ 1 LSB) after each move's end           <= 50 ms   (0 ms / 0 ms: the
//                                                                       error is within the band
//                                                                       when the profile ends)
//   peak |error| over the last 0.3 s of each dwell                     <= 20 um   (16.9 / 17.1 um)
//   max |u| < rated current                                                       (17.7 mA)
// The measured numbers are printed by the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <vector>

#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/sim/sampled_loop.hpp"
#include "support/experiment_support.hpp"

using namespace ehs;

namespace {

/// One rest-to-rest jerk-limited move (7 segments of constant jerk) from p0 to p1, starting at t0.
class JerkLimitedMove {
 public:
  struct Sample {
    double p, v, a, j;
  };
  JerkLimitedMove(double p0, double p1, double t0, double v_max, double a_max, double j_max)
      : p0_(p0), t0_(t0), dir_(p1 >= p0 ? 1.0 : -1.0) {
    const double D = std::fabs(p1 - p0);
    // The fastest profile within the limits: jerk phases Tj, constant-acceleration phase Tc,
    // cruise Tv. With the peak speed v (<= v_max) the acceleration phase covers v (2 Tj + Tc) / 2.
    auto phases = [&](double v, double& Tj, double& Tc) {
      Tj = a_max / j_max;
      if (v * j_max < a_max * a_max) {  // a_max not reached
        Tj = std::sqrt(v / j_max);
        Tc = 0.0;
      } else {
        Tc = v / a_max - Tj;
      }
    };
    double Tj = 0.0, Tc = 0.0;
    double v = v_max;
    phases(v, Tj, Tc);
    if (v * (2.0 * Tj + Tc) > D) {  // no cruise at v_max: bisect the peak speed
      double lo = 0.0, hi = v_max;
      for (int i = 0; i < 200; ++i) {
        v = 0.5 * (lo + hi);
        phases(v, Tj, Tc);
        (v * (2.0 * Tj + Tc) > D ? hi : lo) = v;
      }
      v = lo;
      phases(v, Tj, Tc);
    }
    const double Tv = D > 0.0 ? std::max(0.0, D / v - (2.0 * Tj + Tc)) : 0.0;
    durations_ = {Tj, Tc, Tj, Tv, Tj, Tc, Tj};
    jerks_ = {j_max, 0.0, -j_max, 0.0, -j_max, 0.0, j_max};
    cruise_speed_ = v;
    if (D == 0.0) durations_ = {};
  }
  [[nodiscard]] double end_time() const {
    double t = t0_;
    for (double d : durations_) t += d;
    return t;
  }
  /// The cruise phase [start, end).
  [[nodiscard]] std::array<double, 2> cruise() const {
    const double s = t0_ + durations_[0] + durations_[1] + durations_[2];
    return {s, s + durations_[3]};
  }
  [[nodiscard]] double cruise_speed() const { return cruise_speed_; }
  /// Exact (piecewise cubic) evaluation.
  [[nodiscard]] Sample at(double t) const {
    Sample s{0.0, 0.0, 0.0, 0.0};
    double tau = t - t0_;
    if (tau <= 0.0) return {p0_, 0.0, 0.0, 0.0};
    for (std::size_t i = 0; i < durations_.size(); ++i) {
      const double h = std::min(tau, durations_[i]);
      const double j = jerks_[i];
      s.p += h * (s.v + h * (0.5 * s.a + h * j / 6.0));
      s.v += h * (s.a + 0.5 * h * j);
      s.a += h * j;
      s.j = j;
      tau -= h;
      if (tau <= 0.0) break;
    }
    if (tau > 0.0) s.j = 0.0;  // after the end: at rest
    return {p0_ + dir_ * s.p, dir_ * s.v, dir_ * s.a, dir_ * s.j};
  }

 private:
  double p0_, t0_, dir_;
  std::array<double, 7> durations_{}, jerks_{};
  double cruise_speed_ = 0.0;
};

constexpr double kVmax = 0.1, kAmax = 1.0, kJmax = 20.0;

/// Two moves: 0 -> 20 mm at 0.2 s, then -> -10 mm after a 0.6 s dwell.
struct Plan {
  JerkLimitedMove m1{0.0, 0.020, 0.2, kVmax, kAmax, kJmax};
  JerkLimitedMove m2{0.020, -0.010, m1.end_time() + 0.6, kVmax, kAmax, kJmax};
  double end = m2.end_time() + 0.6;
  /// Before move 2 starts, m2.at() is its start (the end of move 1) at rest.
  [[nodiscard]] JerkLimitedMove::Sample at(double t) const { return t < m1.end_time() ? m1.at(t) : m2.at(t); }
};

/// The host's side: streams the plan's setpoint with all derivatives into the controller, at
/// each sample's time stamp (what a motion task does on the rig).
class Streamer final : public rt::AxisController {
 public:
  Streamer(rt::AxisController& inner, const Plan& plan) : inner_(inner), plan_(plan) {}
  rt::Status step(const rt::AxisInput& in, rt::AxisOutput& out) noexcept override {
    rt::AxisInput s = in;
    const JerkLimitedMove::Sample r = plan_.at(in.time_s);
    s.setpoint_m = r.p;
    s.setpoint_velocity_m_s = r.v;
    s.setpoint_acceleration_m_s2 = r.a;
    s.setpoint_jerk_m_s3 = r.j;
    return inner_.step(s, out);
  }
  void reset() noexcept override { inner_.reset(); }
  [[nodiscard]] double sample_time_s() const noexcept override { return inner_.sample_time_s(); }
  [[nodiscard]] std::span<const rt::DiagnosticInfo> diagnostics() const noexcept override {
    return inner_.diagnostics();
  }

 private:
  rt::AxisController& inner_;
  const Plan& plan_;
};

using test::emulated_experiment;

}  // namespace

// The generator itself: the limits hold, the moves end at rest at their targets.
TEST(RtP2p, ProfileRespectsItsLimitsAndEndsAtTheTarget) {
  const Plan plan;
  double vmax = 0, amax = 0, jmax = 0;
  for (double t = 0.0; t <= plan.end; t += 1e-4) {
    const auto s = plan.at(t);
    vmax = std::max(vmax, std::fabs(s.v));
    amax = std::max(amax, std::fabs(s.a));
    jmax = std::max(jmax, std::fabs(s.j));
  }
  EXPECT_LE(vmax, kVmax * (1 + 1e-12));
  EXPECT_LE(amax, kAmax * (1 + 1e-12));
  EXPECT_LE(jmax, kJmax);
  EXPECT_GT(vmax, 0.99 * kVmax);  // it cruises at the limit
  const auto e1 = plan.m1.at(plan.m1.end_time() + 1e-9);
  const auto e2 = plan.m2.at(plan.m2.end_time() + 1e-9);
  EXPECT_NEAR(e1.p, 0.020, 1e-12);
  EXPECT_NEAR(e2.p, -0.010, 1e-12);
  EXPECT_NEAR(e1.v, 0.0, 1e-12);
  EXPECT_NEAR(e2.a, 0.0, 1e-12);
  EXPECT_GT(plan.m1.cruise()[1] - plan.m1.cruise()[0], 0.04);  // both moves have a cruise phase
  EXPECT_GT(plan.m2.cruise()[1] - plan.m2.cruise()[0], 0.14);
}

TEST(RtP2p, JerkLimitedMovesOnTheEmulatedExperiment) {
  const Plan plan;
  rt::HgesoControllerParams p;  // defaults: the experiment's controller at 1 kHz
  rt::HgesoBacksteppingController ctl(p);
  Streamer host(ctl, plan);
  const sim::RunResult r = sim::simulate_sampled(emulated_experiment(plan.end), host);
  ASSERT_EQ(r.status, sim::RunStatus::Completed) << r.message;
  EXPECT_EQ(r.stats.rejected_samples, 0u);

  double peak_t = 0.0, startup_peak = 0.0, move_peak = 0.0;
  double peak = 0.0, cruise_peak = 0.0, max_u = 0.0;
  const JerkLimitedMove* moves[] = {&plan.m1, &plan.m2};
  std::array<double, 2> settle{0.0, 0.0}, dwell_peak{0.0, 0.0};
  constexpr double kBand_m = 20e-6;  // ~ 1 LSB of the ADC (21 um)
  for (const sim::TraceRow& row : r.trace) {
    const double e = row.x1 - plan.at(row.t).p;
    EXPECT_NEAR(row.x1d, plan.at(row.t).p, 1e-15);  // the controller used the streamed position
    if (std::fabs(e) > peak) peak_t = row.t;
    peak = std::max(peak, std::fabs(e));
    if (row.t < plan.m1.cruise()[0] - 0.1) startup_peak = std::max(startup_peak, std::fabs(e));
    else move_peak = std::max(move_peak, std::fabs(e));
    max_u = std::max(max_u, std::fabs(row.u));
    for (std::size_t i = 0; i < 2; ++i) {
      const auto c = moves[i]->cruise();
      if (row.t >= c[0] && row.t < c[1]) cruise_peak = std::max(cruise_peak, std::fabs(e));
      const double end = moves[i]->end_time();
      const double dwell_end = end + 0.6;
      // Settling: the last time within the dwell that the error was outside the band.
      if (row.t >= end && row.t < dwell_end && std::fabs(e) > kBand_m) settle[i] = row.t - end + 1e-3;
      if (row.t >= dwell_end - 0.3 && row.t < dwell_end) dwell_peak[i] = std::max(dwell_peak[i], std::fabs(e));
    }
  }
  std::printf("[ p2p ] 0 -> 20 mm -> -10 mm, v 0.1 m/s, a 1 m/s^2, j 20 m/s^3: peak |e| %.1f um, cruise %.1f um, "
              "settling to +-20 um %.0f ms / %.0f ms, dwell %.1f / %.1f um, max |u| %.1f mA; peak at %.3f s, start-up %.1f um, moves %.1f um\n",
              peak * 1e6, cruise_peak * 1e6, settle[0] * 1e3, settle[1] * 1e3, dwell_peak[0] * 1e6,
              dwell_peak[1] * 1e6, max_u, peak_t, startup_peak * 1e6, move_peak * 1e6);
  EXPECT_LE(startup_peak, 150e-6);
  EXPECT_LE(move_peak, 50e-6);
  EXPECT_LE(cruise_peak, 25e-6);
  EXPECT_LE(settle[0], 0.050);
  EXPECT_LE(settle[1], 0.050);
  EXPECT_LE(dwell_peak[0], kBand_m);
  EXPECT_LE(dwell_peak[1], kBand_m);
  EXPECT_LT(max_u, p.axis.rated_current_mA);
}

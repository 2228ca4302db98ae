// SPDX-License-Identifier: BSD-3-Clause
// Parameters at run time (sampled_controller.hpp, docs/realtime-core.md): prepare_params()
// validates and derives outside the real-time path; the change takes effect at the start of the
// next step(), keeping every state, without allocation; a refused change keeps the old
// parameters and names the field.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cmath>
#include <numbers>
#include <thread>

#include "support/limit_malloc.hpp"
#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/discrete_hgeso.hpp"
#include "ehs/rt/ehs_rt.h"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"


using namespace ehs;
using namespace ehs::rt;

namespace {

// The nominal plant linearised at rest, exactly discretised (as in test_rt_setpoint.cpp).
struct LinearPlant {
  DiscreteObserverModel m;
  double b;
  std::array<double, 4> z{0, 0, 0, 0};
  LinearPlant(const model::Coefficients& c, double Ts) : m(discretise_observer(c, Ts)), b(model::beta(c, 0, 0, 0, 1.0)) {}
  void advance(double u) {
    std::array<double, 4> n{};
    for (std::size_t i = 0; i < 4; ++i) {
      n[i] = m.Gamma[i] * b * u;
      for (std::size_t j = 0; j < 4; ++j) n[i] += m.Phi[4 * i + j] * z[j];
    }
    z = n;
  }
};

AxisInput sample_at(int k, double y, bool enabled = true) {
  AxisInput in;
  in.time_s = k * 1e-3;
  in.position_m = y;
  in.enabled = enabled;
  return in;
}

// A measured position that moves (a 2 Hz, 10 mm sine): the observer's state is not trivial.
double measured(int k) { return 0.01 * std::sin(2.0 * std::numbers::pi * 2.0 * k * 1e-3); }

HgesoControllerParams proposed_params() {
  HgesoControllerParams p;
  p.reference.frequency_Hz = 2.0;
  return p;
}

}  // namespace

// Closed loop; k1 is doubled between samples 299 and 300. Sample 300 already uses the new k1
// (it differs from a copy that kept the old parameters), not sample 299.
TEST(RtRuntimeParams, K1ChangeTakesEffectAtTheNextSample) {
  const HgesoControllerParams p1 = proposed_params();
  HgesoControllerParams p2 = p1;
  p2.gains.k1 = 2.0 * p1.gains.k1;
  HgesoBacksteppingController a(p1);
  LinearPlant plant(model::derive_coefficients(p1.plant), 1e-3);
  AxisOutput out;
  for (int k = 0; k < 300; ++k) {
    a.step(sample_at(k, plant.z[0]), out);
    plant.advance(out.current_mA);
  }
  HgesoBacksteppingController old = a;  // the same state, the old parameters
  const ParamsUpdate r = a.prepare_params(p2);
  ASSERT_TRUE(r.accepted()) << r.message;
  EXPECT_TRUE(a.params_pending());
  EXPECT_EQ(a.params().gains.k1, p1.gains.k1);  // not before the sample boundary
  AxisOutput oa, oo;
  a.step(sample_at(300, plant.z[0]), oa);
  old.step(sample_at(300, plant.z[0]), oo);
  EXPECT_FALSE(a.params_pending());
  EXPECT_EQ(a.params().gains.k1, p2.gains.k1);
  EXPECT_NE(oa.current_mA, oo.current_mA);
  // The state was kept: the observer's estimate is the old controller's at this sample.
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(a.observer().state()[i], old.observer().state()[i]);
}

// Equal to a controller created with the new gains from the same state. Both controllers see the
// same moving measurement disabled for 200 samples (0 mA applied: the observers' states are
// identical whatever the gains); the change is prepared at sample 150; from sample 200 on, enabled,
// the changed controller and the one created with the new gains give identical outputs for 800
// samples, and differ from one that kept the old gains.
TEST(RtRuntimeParams, ChangedControllerEqualsOneCreatedWithTheNewGains) {
  const HgesoControllerParams p1 = proposed_params();
  HgesoControllerParams p2 = p1;
  p2.gains.k1 = 1.5 * p1.gains.k1;
  p2.gains.k3 = 0.8 * p1.gains.k3;  // changes the k_d bound (derived in prepare_params)
  HgesoBacksteppingController changed(p1), created(p2), kept(p1);
  double max_diff_kept = 0.0;
  for (int k = 0; k < 1000; ++k) {
    if (k == 150) {
      ASSERT_TRUE(changed.prepare_params(p2).accepted());
    }
    const AxisInput in = sample_at(k, measured(k), k >= 200);
    AxisOutput oc, on, ok;
    changed.step(in, oc);
    created.step(in, on);
    kept.step(in, ok);
    if (k < 150) continue;
    ASSERT_EQ(oc.current_mA, on.current_mA) << "sample " << k;
    ASSERT_EQ(oc.k_d, on.k_d) << "sample " << k;
    ASSERT_EQ(oc.status, on.status) << "sample " << k;
    max_diff_kept = std::max(max_diff_kept, std::fabs(ok.current_mA - oc.current_mA));
  }
  EXPECT_GT(max_diff_kept, 0.1);  // mA: the new gains matter
  EXPECT_EQ(changed.kd_max_rad_s(), created.kd_max_rad_s());
  EXPECT_NE(changed.kd_max_rad_s(), kept.kd_max_rad_s());
}

// A new observer bandwidth: the discrete gains Lc (designed at Ts in prepare_params) are those
// of a controller created with it; the estimate itself is kept across the swap.
TEST(RtRuntimeParams, ObserverBandwidthChangeRedesignsLcAndKeepsTheEstimate) {
  const HgesoControllerParams p1 = proposed_params();
  HgesoControllerParams p2 = p1;
  p2.observer.bandwidth_rad_s = 1500.0;
  HgesoBacksteppingController changed(p1), created(p2);
  AxisOutput out;
  for (int k = 0; k < 200; ++k) changed.step(sample_at(k, measured(k)), out);
  HgesoBacksteppingController kept = changed;
  ASSERT_TRUE(changed.prepare_params(p2).accepted());
  EXPECT_EQ(changed.observer().gains(), kept.observer().gains());  // not before the step
  changed.step(sample_at(200, measured(200)), out);
  kept.step(sample_at(200, measured(200)), out);
  EXPECT_EQ(changed.observer().gains(), created.observer().gains());
  EXPECT_NE(changed.observer().gains(), kept.observer().gains());
  // Sample 200 was predicted from the same estimate with the same Phi (same plant) and corrected
  // with the new Lc: z_changed - z_kept = (Lc_new - Lc_old) (y - z1_pred), where
  // y - z1_pred = (y - z1_kept) / (1 - Lc_old,1). So the estimate was kept, not reset.
  const auto& Lo = kept.observer().gains();
  const auto& Ln = changed.observer().gains();
  const double innovation = (measured(200) - kept.observer().state()[0]) / (1.0 - Lo[0]);
  ASSERT_GT(std::fabs(innovation), 0.0);
  for (std::size_t i = 0; i < 4; ++i) {
    const double expected = (Ln[i] - Lo[i]) * innovation;
    EXPECT_NEAR(changed.observer().state()[i] - kept.observer().state()[i], expected,
                1e-9 * (std::fabs(expected) + std::fabs(kept.observer().state()[i])))
        << i;
  }
}

// PID, enabled throughout: its state (I, D, y_{k-1}) does not depend on kp while the output is not
// clipped, so a controller whose kp changes at sample 400 equals, from then on, one created with
// the new kp that saw the same samples.
TEST(RtRuntimeParams, PidKpChangeMidRunEqualsOneCreatedWithTheNewGain) {
  PidControllerParams p1;
  p1.reference.amplitude_m = 0.01;
  p1.reference.frequency_Hz = 2.0;  // the measured sine's
  PidControllerParams p2 = p1;
  p2.pid.kp = 0.5 * p1.pid.kp;
  PidController changed(p1), created(p2);
  int compared = 0;
  double max_diff_before = 0.0;
  for (int k = 0; k < 1000; ++k) {
    if (k == 400) {
      ASSERT_TRUE(changed.prepare_params(p2).accepted());
    }
    const AxisInput in = sample_at(k, 0.99 * measured(k) + 1e-4);
    AxisOutput oc, on;
    changed.step(in, oc);
    created.step(in, on);
    ASSERT_LT(std::fabs(on.current_mA), p1.axis.rated_current_mA);  // not clipped (the premise)
    if (k >= 400) {
      ASSERT_EQ(oc.current_mA, on.current_mA) << "sample " << k;
      ++compared;
    } else {
      max_diff_before = std::max(max_diff_before, std::fabs(oc.current_mA - on.current_mA));
    }
  }
  EXPECT_EQ(compared, 600);
  EXPECT_GT(max_diff_before, 0.1);  // mA: before the change the two gains differed
}

// A refused change keeps the old parameters (the outputs equal an untouched copy's) and the
// message names the field.
TEST(RtRuntimeParams, RefusedChangeKeepsTheOldParametersAndNamesTheField) {
  const HgesoControllerParams p1 = proposed_params();
  HgesoBacksteppingController a(p1);
  AxisOutput out;
  for (int k = 0; k < 100; ++k) a.step(sample_at(k, measured(k)), out);
  HgesoBacksteppingController untouched = a;

  HgesoControllerParams bad = p1;
  bad.gains.k1 = -5.0;
  ParamsUpdate r = a.prepare_params(bad);
  EXPECT_EQ(r.result, ParamsUpdate::Result::Refused);
  EXPECT_NE(r.message.find("controller.k1"), std::string::npos) << r.message;
  EXPECT_NE(r.message.find("-5"), std::string::npos) << r.message;
  EXPECT_FALSE(a.params_pending());

  bad = p1;
  bad.axis.sample_time_s = 2e-3;
  r = a.prepare_params(bad);
  EXPECT_EQ(r.result, ParamsUpdate::Result::Refused);
  EXPECT_NE(r.message.find("axis.sample_time_s: cannot change at run time"), std::string::npos) << r.message;

  bad = p1;
  bad.observer.gains = {1.0, 0.0, 0.0, 0.0};  // given Lc with an unstable error dynamics
  r = a.prepare_params(bad);
  EXPECT_EQ(r.result, ParamsUpdate::Result::Refused);
  EXPECT_NE(r.message.find("observer"), std::string::npos) << r.message;

  bad = p1;
  bad.reference.shaper_bandwidth_rad_s = 0.0;
  r = a.prepare_params(bad);
  EXPECT_EQ(r.result, ParamsUpdate::Result::Refused);
  EXPECT_NE(r.message.find("reference.shaper_bandwidth_rad_s"), std::string::npos) << r.message;

  for (int k = 100; k < 300; ++k) {
    AxisOutput oa, ou;
    a.step(sample_at(k, measured(k)), oa);
    untouched.step(sample_at(k, measured(k)), ou);
    ASSERT_EQ(oa.current_mA, ou.current_mA) << "sample " << k;
  }
  EXPECT_EQ(a.params().gains.k1, p1.gains.k1);
}

// What cannot change at run time, per law; a second change before a step is Busy.
TEST(RtRuntimeParams, LawRulesAndBusy) {
  LadrcControllerParams l;
  LadrcController ladrc(l);
  LadrcControllerParams l3 = l;
  l3.ladrc.order = 3;
  ParamsUpdate r = ladrc.prepare_params(l3);
  EXPECT_EQ(r.result, ParamsUpdate::Result::Refused);
  EXPECT_NE(r.message.find("ladrc.order: cannot change at run time"), std::string::npos) << r.message;

  ConventionalBacksteppingParams b;
  ConventionalBackstepping bs(b);
  ConventionalBacksteppingParams bo = b;
  bo.pressure_source = PressureSource::Observer;
  r = bs.prepare_params(bo);
  EXPECT_EQ(r.result, ParamsUpdate::Result::Refused);
  EXPECT_NE(r.message.find("pressure_source: cannot change at run time"), std::string::npos) << r.message;

  PidControllerParams p;
  PidController pid(p);
  PidControllerParams p2 = p;
  p2.pid.ki = 1000.0;
  EXPECT_TRUE(pid.prepare_params(p2).accepted());
  p2.pid.ki = 2000.0;
  r = pid.prepare_params(p2);
  EXPECT_EQ(r.result, ParamsUpdate::Result::Busy);
  AxisOutput out;
  pid.step(sample_at(0, 0.0), out);
  EXPECT_EQ(pid.pid().params().ki, 1000.0);  // the first change, not the busy one
  EXPECT_TRUE(pid.prepare_params(p2).accepted());
  pid.step(sample_at(1, 0.0), out);
  EXPECT_EQ(pid.pid().params().ki, 2000.0);
}

// Axis settings that may change: the rated current (saturation) takes effect at the next sample.
TEST(RtRuntimeParams, RatedCurrentChange) {
  PidControllerParams p;
  PidController pid(p);
  AxisOutput out;
  pid.step(sample_at(0, -0.02), out);  // a large error: saturated at 50 mA
  EXPECT_EQ(out.status, Status::Saturated);
  EXPECT_EQ(out.current_mA, 50.0);
  PidControllerParams q = p;
  q.axis.rated_current_mA = 20.0;
  ASSERT_TRUE(pid.prepare_params(q).accepted());
  pid.step(sample_at(1, -0.02), out);
  EXPECT_EQ(out.current_mA, 20.0);
}

// No heap allocation in step() across swaps, for every controller: the changes are prepared
// outside the counted window, the steps that take them are counted.
TEST(RtRuntimeParams, NoHeapAllocationInStepAcrossSwaps) {
  HgesoControllerParams hp = proposed_params();
  HgesoBacksteppingController h(hp);
  ConventionalBacksteppingParams bp;
  bp.pressure_source = PressureSource::Observer;
  ConventionalBackstepping b(bp);
  PidControllerParams pp;
  PidController pid(pp);
  LadrcControllerParams lp;
  LadrcController ladrc(lp);
  long total = 0;
  for (int round = 0; round < 10; ++round) {
    hp.gains.k1 *= 1.05;
    hp.observer.bandwidth_rad_s = 1500.0 + 50.0 * round;
    bp.gains.k1b *= 1.01;
    pp.pid.kp *= 0.97;
    lp.ladrc.observer_bandwidth_rad_s = 300.0 + 10.0 * round;
    ASSERT_TRUE(h.prepare_params(hp).accepted());
    ASSERT_TRUE(b.prepare_params(bp).accepted());
    ASSERT_TRUE(pid.prepare_params(pp).accepted());
    ASSERT_TRUE(ladrc.prepare_params(lp).accepted());
    ehs::test::CountAllocations counter;
    AxisOutput out;
    for (int k = round * 100; k < round * 100 + 100; ++k) {
      const AxisInput in = sample_at(k, measured(k));
      h.step(in, out);
      b.step(in, out);
      pid.step(in, out);
      ladrc.step(in, out);
    }
    counter.stop();
    total += counter.count();
    EXPECT_FALSE(h.params_pending() || b.params_pending() || pid.params_pending() || ladrc.params_pending());
  }
  EXPECT_EQ(total, 0);
  EXPECT_EQ(h.params().gains.k1, hp.gains.k1);
}

// One non-real-time thread prepares changes while this thread steps (the SPSC handoff): every
// accepted change is taken by a step, every output is finite.
TEST(RtRuntimeParams, ConcurrentPrepareAndStep) {
  HgesoControllerParams p = proposed_params();
  HgesoBacksteppingController h(p);
  std::atomic<bool> stop{false};
  std::atomic<int> accepted{0};
  std::thread producer([&] {
    HgesoControllerParams q = p;
    for (int i = 0; !stop.load(); ++i) {
      q.gains.k1 = p.gains.k1 * (1.0 + 0.1 * (i % 3));
      if (h.prepare_params(q).accepted()) ++accepted;
      std::this_thread::yield();
    }
  });
  bool finite = true;
  AxisOutput out;
  int k = 0;
  // Until 20 changes were taken (bounded: at most 2e7 samples; on a loaded machine the producer
  // may get few time slices).
  for (; k < 20000000 && accepted.load() < 20; ++k) {
    h.step(sample_at(k, measured(k)), out);
    finite = finite && std::isfinite(out.current_mA);
  }
  stop = true;
  producer.join();
  AxisOutput last;
  h.step(sample_at(k, measured(k)), last);  // takes a change published after the loop
  EXPECT_TRUE(finite);
  EXPECT_GE(accepted.load(), 20);
  EXPECT_FALSE(h.params_pending());
}

// The C ABI: ehs_rt_update_params publishes, refuses with the field named, says pending, and
// refuses a struct of another controller type.
TEST(RtRuntimeParams, CAbi) {
  ehs_rt_params p;
  ehs_rt_default_params(&p);
  char err[256];
  ehs_rt_controller* c = nullptr;
  ASSERT_EQ(ehs_rt_create(&p, &c, err, sizeof err), EHS_RT_OK) << err;
  ehs_rt_input in;
  ehs_rt_default_input(&in);
  ehs_rt_output out;
  out.struct_size = sizeof out;
  ehs_rt_step(c, &in, &out);

  ehs_rt_params q = p;
  q.k1 = -1.0;
  EXPECT_EQ(ehs_rt_update_params(c, &q, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_NE(std::string(err).find("controller.k1"), std::string::npos) << err;
  EXPECT_EQ(ehs_rt_params_pending(c), 0);

  q.k1 = 2.0 * p.k1;
  EXPECT_EQ(ehs_rt_update_params(c, &q, err, sizeof err), EHS_RT_OK) << err;
  EXPECT_EQ(ehs_rt_params_pending(c), 1);
  EXPECT_EQ(ehs_rt_update_params(c, &q, err, sizeof err), EHS_RT_PARAMS_PENDING);
  in.time_s = 1e-3;
  ehs_rt_step(c, &in, &out);
  EXPECT_EQ(ehs_rt_params_pending(c), 0);

  ehs_rt_pid_params pp;
  ehs_rt_default_pid_params(&pp);
  EXPECT_EQ(ehs_rt_update_pid_params(c, &pp, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_NE(std::string(err).find("not a pid (ehs_rt_create_pid)"), std::string::npos) << err;
  EXPECT_EQ(ehs_rt_update_params(nullptr, &q, err, sizeof err), EHS_RT_NULL_ARGUMENT);
  q.struct_size = 8;
  EXPECT_EQ(ehs_rt_update_params(c, &q, err, sizeof err), EHS_RT_BAD_STRUCT_SIZE);
  ehs_rt_destroy(c);
}

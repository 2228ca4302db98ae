// SPDX-License-Identifier: BSD-3-Clause
// TunableController (tunable_controller.hpp): every controller of the core with run-time
// parameters is reached through the interface alone (prepare_params, params_pending), and the C
// ABI, which keeps that interface at create, routes each ehs_rt_update_* to its own controller
// type only.
#include <gtest/gtest.h>

#include <array>
#include <memory>
#include <string>
#include <type_traits>

#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/ehs_rt.h"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/p_velocity_ff.hpp"
#include "ehs/rt/pid.hpp"
#include "ehs/rt/tunable_controller.hpp"

using namespace ehs::rt;

namespace {

static_assert(std::is_base_of_v<TunableController<HgesoControllerParams>, HgesoBacksteppingController>);
static_assert(std::is_base_of_v<TunableController<ConventionalBacksteppingParams>, ConventionalBackstepping>);
static_assert(std::is_base_of_v<TunableController<PidControllerParams>, PidController>);
static_assert(std::is_base_of_v<TunableController<LadrcControllerParams>, LadrcController>);
static_assert(std::is_base_of_v<TunableController<PVelocityFfControllerParams>, PVelocityFfController>);

// Through the interface only: accepted -> pending -> a second change is Busy -> the step takes
// it; a refused change names the field and leaves nothing pending.
template <class Controller>
void exercise(const typename Controller::Params& p, typename Controller::Params bad, const std::string& field) {
  Controller c(p);
  AxisController& axis = c;
  TunableController<typename Controller::Params>& t = c;
  const Tunable& q = c;
  AxisInput in;
  AxisOutput out;
  axis.step(in, out);

  const ParamsUpdate refused = t.prepare_params(bad);
  EXPECT_EQ(refused.result, ParamsUpdate::Result::Refused);
  EXPECT_NE(refused.message.find(field), std::string::npos) << refused.message;
  EXPECT_FALSE(q.params_pending());

  EXPECT_TRUE(t.prepare_params(p).accepted());
  EXPECT_TRUE(q.params_pending());
  EXPECT_EQ(t.prepare_params(p).result, ParamsUpdate::Result::Busy);
  in.time_s = p.axis.sample_time_s;
  axis.step(in, out);
  EXPECT_FALSE(q.params_pending());
}

}  // namespace

TEST(TunableController, EveryControllerWithRuntimeParamsThroughTheInterface) {
  {
    HgesoControllerParams p, bad;
    bad.gains.k1 = -1.0;
    exercise<HgesoBacksteppingController>(p, bad, "k1");
  }
  {
    ConventionalBacksteppingParams p, bad;
    bad.axis.sample_time_s = 2 * p.axis.sample_time_s;
    exercise<ConventionalBackstepping>(p, bad, "sample_time_s");
  }
  {
    PidControllerParams p, bad;
    bad.axis.sample_time_s = 2 * p.axis.sample_time_s;
    exercise<PidController>(p, bad, "sample_time_s");
  }
  {
    LadrcControllerParams p, bad;
    bad.axis.sample_time_s = 2 * p.axis.sample_time_s;
    exercise<LadrcController>(p, bad, "sample_time_s");
  }
  {
    PVelocityFfControllerParams p, bad;
    bad.axis.sample_time_s = 2 * p.axis.sample_time_s;
    exercise<PVelocityFfController>(p, bad, "sample_time_s");
  }
}

// The C ABI: each of the five controller types against each of the five update functions; only
// its own is accepted (and then pending until a step), the others are refused with the name of
// the type they expect, leaving nothing pending.
TEST(TunableController, CAbiRoutesEachUpdateToItsOwnControllerType) {
  ehs_rt_params hp;
  ehs_rt_default_params(&hp);
  ehs_rt_backstepping_params bp;
  ehs_rt_default_backstepping_params(&bp, EHS_RT_BACKSTEPPING_PRINTED);
  ehs_rt_pid_params pp;
  ehs_rt_default_pid_params(&pp);
  ehs_rt_ladrc_params lp;
  ehs_rt_default_ladrc_params(&lp);
  ehs_rt_p_vff_params vp;
  ehs_rt_default_p_vff_params(&vp);
  char err[256];
  const auto update = [&](int type, ehs_rt_controller* c) {
    switch (type) {
      case 0: return ehs_rt_update_params(c, &hp, err, sizeof err);
      case 1: return ehs_rt_update_backstepping_params(c, &bp, err, sizeof err);
      case 2: return ehs_rt_update_pid_params(c, &pp, err, sizeof err);
      case 3: return ehs_rt_update_ladrc_params(c, &lp, err, sizeof err);
      default: return ehs_rt_update_p_vff_params(c, &vp, err, sizeof err);
    }
  };
  const auto create = [&](int type, ehs_rt_controller** c) {
    switch (type) {
      case 0: return ehs_rt_create(&hp, c, err, sizeof err);
      case 1: return ehs_rt_create_backstepping(&bp, c, err, sizeof err);
      case 2: return ehs_rt_create_pid(&pp, c, err, sizeof err);
      case 3: return ehs_rt_create_ladrc(&lp, c, err, sizeof err);
      default: return ehs_rt_create_p_vff(&vp, c, err, sizeof err);
    }
  };
  // The registry's controller.type names (the generated functions' messages).
  const std::array<const char*, 5> names = {"proposed", "backstepping", "pid", "ladrc", "p_vff"};
  for (int created = 0; created < 5; ++created) {
    ehs_rt_controller* c = nullptr;
    ASSERT_EQ(create(created, &c), EHS_RT_OK) << err;
    for (int used = 0; used < 5; ++used) {
      if (used == created) continue;
      EXPECT_EQ(update(used, c), EHS_RT_INVALID_PARAMS) << created << " " << used;
      EXPECT_NE(std::string(err).find(std::string("not a ") + names[static_cast<std::size_t>(used)] + " ("),
                std::string::npos)
          << err;
      EXPECT_EQ(ehs_rt_params_pending(c), 0);
    }
    EXPECT_EQ(update(created, c), EHS_RT_OK) << err;
    EXPECT_EQ(ehs_rt_params_pending(c), 1) << created;
    EXPECT_EQ(update(created, c), EHS_RT_PARAMS_PENDING) << created;
    ehs_rt_input in;
    ehs_rt_default_input(&in);
    ehs_rt_output out;
    out.struct_size = sizeof out;
    ehs_rt_step(c, &in, &out);
    EXPECT_EQ(ehs_rt_params_pending(c), 0) << created;
    ehs_rt_destroy(c);
  }
  EXPECT_EQ(ehs_rt_params_pending(nullptr), 0);
}

// The status joined the enum with the value and the type it had as a macro (the ABI kept: -104).
TEST(TunableController, ParamsPendingKeepsItsValueAndName) {
  static_assert(std::is_same_v<decltype(EHS_RT_PARAMS_PENDING), ehs_rt_status>);
  EXPECT_EQ(static_cast<int>(EHS_RT_PARAMS_PENDING), -104);
  EXPECT_STREQ(ehs_rt_status_name(EHS_RT_PARAMS_PENDING), "params_pending");
}

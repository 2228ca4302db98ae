// SPDX-License-Identifier: BSD-3-Clause
// The versioned C ABI (ehs_rt.h) for every controller: defaults equal the C++ defaults, steps
// equal the C++ controller's, struct_size rules (a client of an older, smaller layout gets the
// defaults of the fields it does not know; too small a size is refused by name).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>
#include <string>

#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/ehs_rt.h"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/p_velocity_ff.hpp"
#include "ehs/rt/pid.hpp"
#include "ehs/version.hpp"

using namespace ehs::rt;

namespace {
template <class Make>
void expect_same_steps(ehs_rt_controller* h, AxisController& cpp, Make) {
  for (int k = 0; k < 50; ++k) {
    ehs_rt_input in;
    ehs_rt_default_input(&in);
    in.time_s = k * 1e-3;
    in.position_m = (k == 20) ? std::numeric_limits<double>::quiet_NaN() : 1e-4 * k;
    in.load_pressure_Pa = 1e6;
    if (k >= 30) in.setpoint_m = 0.002;
    in.enabled = k < 40 || k > 44;
    ehs_rt_output out;
    out.struct_size = sizeof out;
    AxisInput ci{in.time_s, in.position_m, in.load_pressure_Pa};
    ci.setpoint_m = in.setpoint_m;
    ci.enabled = in.enabled != 0;
    AxisOutput ref;
    EXPECT_EQ(static_cast<int>(ehs_rt_step(h, &in, &out)), static_cast<int>(cpp.step(ci, ref)));
    EXPECT_EQ(out.current_mA, ref.current_mA);
    EXPECT_EQ(out.reference_m, ref.reference_m);
    EXPECT_EQ(out.diagnostics[0], ref.diagnostics[0]);
  }
}
}  // namespace

TEST(RtCAbi, VersionQuery) {
  EXPECT_EQ(ehs_rt_abi_version(), EHS_RT_ABI_VERSION);
  EXPECT_EQ(ehs_rt_abi_version() >> 16, 1u);
}

// The library's version is ehs's (project(VERSION)); its major part is the SONAME's. The ABI's
// major version moves with it (ehs_rt.h, "TWO VERSIONS"): 1 while ehs is 0.x. ehs --version,
// ehs.__version__, the SONAME and the .pc files are checked against the same version by
// tests/release/version_test.py.
TEST(RtCAbi, LibraryVersionIsTheProjectVersion) {
  ASSERT_NE(ehs_rt_library_version(), nullptr);
  EXPECT_STREQ(ehs_rt_library_version(), EHS_VERSION_STRING);
  const std::string v = ehs_rt_library_version();
  EXPECT_EQ(v, std::to_string(EHS_VERSION_MAJOR) + "." + std::to_string(EHS_VERSION_MINOR) + "." +
                   std::to_string(EHS_VERSION_PATCH));
  EXPECT_EQ(ehs_rt_abi_version() >> 16, static_cast<unsigned>(EHS_VERSION_MAJOR) + 1u);
  EXPECT_GE(ehs_rt_abi_version(), 0x00010004u);  // the function exists since ABI 1.4
}

TEST(RtCAbi, EveryControllerStepsLikeItsCppClass) {
  char err[256];
  ehs_rt_controller* h = nullptr;
  {
    ehs_rt_backstepping_params p;
    ehs_rt_default_backstepping_params(&p, EHS_RT_BACKSTEPPING_TUNED);
    EXPECT_EQ(p.k0b, 1e5);
    EXPECT_EQ(p.k2b, 1500.0);
    ASSERT_EQ(ehs_rt_create_backstepping(&p, &h, err, sizeof err), EHS_RT_OK) << err;
    ConventionalBackstepping cpp(tuned_1khz_variant(ConventionalBacksteppingParams{}));
    expect_same_steps(h, cpp, 0);
    ehs_rt_destroy(h);
  }
  {
    ehs_rt_pid_params p;
    ehs_rt_default_pid_params(&p);
    p.kp = 2e4;
    ASSERT_EQ(ehs_rt_create_pid(&p, &h, err, sizeof err), EHS_RT_OK) << err;
    PidControllerParams cp;
    cp.pid.kp = 2e4;
    PidController cpp(cp);
    expect_same_steps(h, cpp, 0);
    ehs_rt_destroy(h);
  }
  {
    ehs_rt_ladrc_params p;
    ehs_rt_default_ladrc_params(&p);
    p.order = 2;
    ASSERT_EQ(ehs_rt_create_ladrc(&p, &h, err, sizeof err), EHS_RT_OK) << err;
    LadrcControllerParams cp;
    cp.ladrc.order = 2;
    LadrcController cpp(cp);
    expect_same_steps(h, cpp, 0);
    EXPECT_STREQ(ehs_rt_diagnostic_name(h, 2), "f_hat");
    ehs_rt_destroy(h);
  }
  {
    // The generated functions of a registry row's C struct (P + velocity feedforward).
    ehs_rt_p_vff_params p;
    ehs_rt_default_p_vff_params(&p);
    EXPECT_EQ(p.struct_size, sizeof p);
    EXPECT_EQ(p.kp_1_s, PVelocityFfParams{}.kp_1_s);
    p.kp_1_s = 150.0;
    p.velocity_feedforward = 0.8;
    ASSERT_EQ(ehs_rt_create_p_vff(&p, &h, err, sizeof err), EHS_RT_OK) << err;
    PVelocityFfControllerParams cp;
    cp.law.kp_1_s = 150.0;
    cp.law.velocity_feedforward = 0.8;
    PVelocityFfController cpp(cp);
    expect_same_steps(h, cpp, 0);
    EXPECT_STREQ(ehs_rt_diagnostic_name(h, 0), cpp.diagnostics()[0].name.data());
    // A refused value names its field; a struct_size below the first version is refused.
    p.kp_1_s = -1.0;
    ehs_rt_controller* bad = nullptr;
    EXPECT_EQ(ehs_rt_update_p_vff_params(h, &p, err, sizeof err), EHS_RT_INVALID_PARAMS);
    EXPECT_NE(std::string(err).find("kp_1_s"), std::string::npos) << err;
    EXPECT_EQ(ehs_rt_create_p_vff(&p, &bad, err, sizeof err), EHS_RT_INVALID_PARAMS);
    EXPECT_EQ(bad, nullptr);
    p.kp_1_s = 150.0;
    p.struct_size = EHS_RT_P_VFF_PARAMS_MIN_SIZE - 1;
    EXPECT_EQ(ehs_rt_create_p_vff(&p, &bad, err, sizeof err), EHS_RT_BAD_STRUCT_SIZE);
    ehs_rt_destroy(h);
  }
  {
    ehs_rt_params p;
    ehs_rt_default_params(&p);
    ASSERT_EQ(ehs_rt_create(&p, &h, err, sizeof err), EHS_RT_OK) << err;
    HgesoBacksteppingController cpp{HgesoControllerParams{}};
    expect_same_steps(h, cpp, 0);
    ehs_rt_destroy(h);
  }
}

// A client compiled against the version-1.0 layout (without reference_shaper_bandwidth_rad_s):
// its struct_size ends before that field, so the field takes its default even if the bytes
// after the client's struct hold garbage.
TEST(RtCAbi, OlderLayoutGetsDefaultsForNewFields) {
  ehs_rt_pid_params p;
  ehs_rt_default_pid_params(&p);
  p.reference_shaper_bandwidth_rad_s = -1.0;  // invalid: refused when the library reads it
  char err[256];
  ehs_rt_controller* h = nullptr;
  EXPECT_EQ(ehs_rt_create_pid(&p, &h, err, sizeof err), EHS_RT_INVALID_PARAMS);
  EXPECT_NE(std::strstr(err, "shaper_bandwidth_rad_s"), nullptr) << err;
  p.struct_size = EHS_RT_PID_PARAMS_MIN_SIZE;  // the older client: the field is not read
  EXPECT_EQ(ehs_rt_create_pid(&p, &h, err, sizeof err), EHS_RT_OK) << err;
  ehs_rt_destroy(h);
  p.struct_size = EHS_RT_PID_PARAMS_MIN_SIZE - 1;
  EXPECT_EQ(ehs_rt_create_pid(&p, &h, err, sizeof err), EHS_RT_BAD_STRUCT_SIZE);
  EXPECT_NE(std::strstr(err, "struct_size"), nullptr) << err;
  EXPECT_EQ(h, nullptr);
}

TEST(RtCAbi, InputAndOutputSizes) {
  ehs_rt_params p;
  ehs_rt_default_params(&p);
  ehs_rt_controller* h = nullptr;
  ASSERT_EQ(ehs_rt_create(&p, &h, nullptr, 0), EHS_RT_OK);
  ehs_rt_input in;
  ehs_rt_default_input(&in);
  in.setpoint_m = 0.01;  // beyond the 1.0 input: ignored with the smaller size
  in.struct_size = EHS_RT_INPUT_MIN_SIZE;
  ehs_rt_output out;
  std::memset(&out, 0xff, sizeof out);
  out.struct_size = EHS_RT_OUTPUT_MIN_SIZE;  // an output without diagnostics
  EXPECT_EQ(ehs_rt_step(h, &in, &out), EHS_RT_OK);
  EXPECT_EQ(out.reference_m, 0.0);  // the built-in sine at t = 0, not the streamed 0.01
  unsigned char ff[sizeof(double)];
  std::memset(ff, 0xff, sizeof ff);
  EXPECT_EQ(std::memcmp(&out.diagnostics[0], ff, sizeof ff), 0);  // not written
  in.struct_size = 0;
  out.struct_size = sizeof out;
  EXPECT_EQ(ehs_rt_step(h, &in, &out), EHS_RT_BAD_STRUCT_SIZE);
  EXPECT_EQ(out.status, EHS_RT_BAD_STRUCT_SIZE);
  EXPECT_EQ(out.current_mA, 0.0);
  EXPECT_EQ(ehs_rt_step(h, nullptr, &out), EHS_RT_NULL_ARGUMENT);
  EXPECT_EQ(out.status, EHS_RT_NULL_ARGUMENT);
  EXPECT_STREQ(ehs_rt_status_name(EHS_RT_BAD_STRUCT_SIZE), "bad_struct_size");
  EXPECT_STREQ(ehs_rt_status_name(EHS_RT_PARAMS_PENDING), "params_pending");
  ehs_rt_destroy(h);
}

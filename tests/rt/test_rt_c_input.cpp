// SPDX-License-Identifier: BSD-3-Clause
// The C ABI's input struct ehs_rt_input, generated from AxisInput::describe() (tools/gen_c_abi.cpp):
// its version-1.0 layout is unchanged, every described field maps to the C field of its name and
// type (both ways, as ehs_rt_step and ehs_rt_default_input map it), and the description's rules.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "../../src/rt/c_abi/c_abi_map.hpp"  // the C ABI internals (ehs_c_abi_internal)
#include "support/limit_malloc.hpp"
#include "ehs/rt/ehs_rt.h"
#include "ehs/rt/hgeso_controller.hpp"


namespace {

using ehs::rt::AxisInput;
using ehs::rt::c_abi::CType;
using ehs::rt::c_abi::Slot;

/// The input struct of ABI version 1.0 as it was declared before it was generated: a client
/// compiled then must find every field where it put it.
struct InputV1_0 {
  std::size_t struct_size;
  double time_s, position_m, load_pressure_Pa, setpoint_m, setpoint_velocity_m_s, setpoint_acceleration_m_s2,
      setpoint_jerk_m_s3;
  int enabled;
};

TEST(RtCInput, VersionOneLayoutIsUnchanged) {
  EXPECT_EQ(offsetof(ehs_rt_input, struct_size), offsetof(InputV1_0, struct_size));
  EXPECT_EQ(offsetof(ehs_rt_input, time_s), offsetof(InputV1_0, time_s));
  EXPECT_EQ(offsetof(ehs_rt_input, position_m), offsetof(InputV1_0, position_m));
  EXPECT_EQ(offsetof(ehs_rt_input, load_pressure_Pa), offsetof(InputV1_0, load_pressure_Pa));
  EXPECT_EQ(offsetof(ehs_rt_input, setpoint_m), offsetof(InputV1_0, setpoint_m));
  EXPECT_EQ(offsetof(ehs_rt_input, setpoint_velocity_m_s), offsetof(InputV1_0, setpoint_velocity_m_s));
  EXPECT_EQ(offsetof(ehs_rt_input, setpoint_acceleration_m_s2), offsetof(InputV1_0, setpoint_acceleration_m_s2));
  EXPECT_EQ(offsetof(ehs_rt_input, setpoint_jerk_m_s3), offsetof(InputV1_0, setpoint_jerk_m_s3));
  EXPECT_EQ(offsetof(ehs_rt_input, enabled), offsetof(InputV1_0, enabled));
  EXPECT_TRUE((std::is_same_v<decltype(ehs_rt_input::enabled), int>));
  // Still 1.0: nothing appended to the input through ABI 1.8 (1.4 added a function, 1.5 and 1.6
  // params fields, 1.7 changed a default, 1.8 added a controller). A field appended to the input
  // raises the ABI version (ehs_rt.h) and must update this test.
  EXPECT_EQ(sizeof(ehs_rt_input), sizeof(InputV1_0));
  EXPECT_EQ(EHS_RT_INPUT_MIN_SIZE, offsetof(InputV1_0, load_pressure_Pa) + sizeof(double));
}

/// Every described field of AxisInput: its name, C type and address in the object walked.
struct Described {
  std::string name;
  CType type;
  void* address;
};
struct ListFields {
  std::vector<Described> out;
  void number(double& x, const ehs::param::Info& i, const ehs::param::Range&) {
    out.push_back({std::string(i.name), CType::Double, &x});
  }
  void flag(bool& b, const ehs::param::Info& i) { out.push_back({std::string(i.name), CType::Int, &b}); }
};

std::vector<Described> described(AxisInput& in) {
  ListFields l;
  ehs::rt::c_abi::describe_c(in, l);
  return l.out;
}

std::span<const Slot> input_slots() { return ehs::rt::c_abi::detail::slots_of(static_cast<const ehs_rt_input*>(nullptr)); }

TEST(RtCInput, EveryDescribedFieldHasItsCField) {
  AxisInput in;
  const auto fields = described(in);
  const auto slots = input_slots();
  ASSERT_EQ(fields.size(), slots.size()) << "a field of AxisInput::describe() is not in ehs_rt_input (regenerate)";
  std::size_t end = offsetof(ehs_rt_input, time_s);
  for (std::size_t k = 0; k < fields.size(); ++k) {
    EXPECT_EQ(fields[k].name, slots[k].c_name);
    EXPECT_EQ(fields[k].type, slots[k].type) << fields[k].name;
    EXPECT_GE(slots[k].offset, end) << fields[k].name << ": fields are in description order";
    end = slots[k].offset + (slots[k].type == CType::Double ? sizeof(double) : sizeof(int));
  }
  EXPECT_LE(end, sizeof(ehs_rt_input));
}

// C -> C++ as ehs_rt_step reads it: every field, each from its own offset.
TEST(RtCInput, StepReadsEveryFieldFromItsOffset) {
  ehs_rt_input c;
  std::memset(&c, 0, sizeof c);
  c.struct_size = sizeof c;
  const auto slots = input_slots();
  for (std::size_t k = 0; k < slots.size(); ++k) {
    unsigned char* at = reinterpret_cast<unsigned char*>(&c) + slots[k].offset;
    if (slots[k].type == CType::Double) {
      const double v = 1.5 + static_cast<double>(k);
      std::memcpy(at, &v, sizeof v);
    } else {
      const int v = 0;  // a flag whose default is true: reading it is seen
      std::memcpy(at, &v, sizeof v);
    }
  }
  AxisInput p;
  ASSERT_EQ(ehs::rt::c_abi::detail::params_from_c(c, p), "");
  const auto fields = described(p);
  for (std::size_t k = 0; k < fields.size(); ++k) {
    if (fields[k].type == CType::Double) {
      EXPECT_EQ(*static_cast<double*>(fields[k].address), 1.5 + static_cast<double>(k)) << fields[k].name;
    } else {
      EXPECT_FALSE(*static_cast<bool*>(fields[k].address)) << fields[k].name;
    }
  }
  EXPECT_EQ(p.setpoint_jerk_m_s3, c.setpoint_jerk_m_s3);
  EXPECT_FALSE(p.enabled);

  // Beyond struct_size: not read, the field keeps AxisInput's "not given".
  c.struct_size = EHS_RT_INPUT_MIN_SIZE;
  AxisInput q;
  ASSERT_EQ(ehs::rt::c_abi::detail::params_from_c(c, q), "");
  EXPECT_EQ(q.load_pressure_Pa, c.load_pressure_Pa);
  EXPECT_TRUE(std::isnan(q.setpoint_m));
  EXPECT_TRUE(q.enabled);
}

// C++ -> C as ehs_rt_default_input writes it: AxisInput's defaults.
TEST(RtCInput, DefaultInputIsAxisInputsDefaults) {
  ehs_rt_input c;
  std::memset(&c, 0x5a, sizeof c);
  ehs_rt_default_input(&c);
  EXPECT_EQ(c.struct_size, sizeof c);
  AxisInput d;
  const auto fields = described(d);
  const auto slots = input_slots();
  ASSERT_EQ(fields.size(), slots.size());
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const unsigned char* at = reinterpret_cast<const unsigned char*>(&c) + slots[k].offset;
    if (fields[k].type == CType::Double) {
      double v = 0.0;
      std::memcpy(&v, at, sizeof v);
      const double want = *static_cast<double*>(fields[k].address);
      EXPECT_TRUE(std::isnan(want) ? std::isnan(v) : v == want) << fields[k].name << " = " << v;
    } else {
      int v = -1;
      std::memcpy(&v, at, sizeof v);
      EXPECT_EQ(v, *static_cast<bool*>(fields[k].address) ? 1 : 0) << fields[k].name;
    }
  }
}

// Through the public API: a streamed setpoint with all its derivatives given steps as the C++
// controller does with the same input (the proposed law (55) uses each derivative).
TEST(RtCInput, StreamedSetpointWithDerivativesStepsAsCpp) {
  ehs_rt_params cp;
  ehs_rt_default_params(&cp);
  ehs_rt_controller* h = nullptr;
  ASSERT_EQ(ehs_rt_create(&cp, &h, nullptr, 0), EHS_RT_OK);
  ehs::rt::HgesoBacksteppingController cpp{ehs::rt::HgesoControllerParams{}};
  for (int k = 0; k < 40; ++k) {
    const double t = k * 1e-3;
    ehs_rt_input in;
    ehs_rt_default_input(&in);
    in.time_s = t;
    in.position_m = 1e-4 * std::sin(3.0 * t);
    in.setpoint_m = 0.003 * t;
    in.setpoint_velocity_m_s = 0.003 + 0.1 * k;
    in.setpoint_acceleration_m_s2 = 2.0 * k;
    in.setpoint_jerk_m_s3 = 30.0 * k;
    AxisInput ci;
    ci.time_s = in.time_s;
    ci.position_m = in.position_m;
    ci.setpoint_m = in.setpoint_m;
    ci.setpoint_velocity_m_s = in.setpoint_velocity_m_s;
    ci.setpoint_acceleration_m_s2 = in.setpoint_acceleration_m_s2;
    ci.setpoint_jerk_m_s3 = in.setpoint_jerk_m_s3;
    ehs_rt_output out;
    out.struct_size = sizeof out;
    ehs::rt::AxisOutput ref;
    EXPECT_EQ(static_cast<int>(ehs_rt_step(h, &in, &out)), static_cast<int>(cpp.step(ci, ref)));
    EXPECT_EQ(out.current_mA, ref.current_mA) << k;
    EXPECT_EQ(out.reference_m, ref.reference_m) << k;
  }
  ehs_rt_destroy(h);
}

// ehs_rt_step walks the description to read the input: no heap allocation, whole or shorter input.
TEST(RtCInput, StepDoesNotAllocate) {
  ehs_rt_params cp;
  ehs_rt_default_params(&cp);
  ehs_rt_controller* h = nullptr;
  ASSERT_EQ(ehs_rt_create(&cp, &h, nullptr, 0), EHS_RT_OK);
  long bad = 0;
  ehs::test::CountAllocations counter;
  for (int k = 0; k < 2000; ++k) {
    ehs_rt_input in;
    ehs_rt_default_input(&in);
    in.time_s = k * 1e-3;
    in.position_m = (k % 500 == 250) ? std::nan("") : 1e-4;
    if (k > 1000) in.setpoint_m = 0.001;
    if (k % 2 == 1) in.struct_size = EHS_RT_INPUT_MIN_SIZE;
    in.enabled = k < 1500 || k > 1600;
    ehs_rt_output out;
    out.struct_size = sizeof out;
    if (ehs_rt_step(h, &in, &out) < 0) ++bad;
  }
  counter.stop();
  EXPECT_EQ(counter.count(), 0);
  EXPECT_GT(bad, 0);  // the fault path ran too
  ehs_rt_destroy(h);
}

TEST(RtCInput, DescribedRules) {
  AxisInput in;
  EXPECT_EQ(ehs::param::check(in), "");  // the optional fields' NaN = not given
  in.setpoint_velocity_m_s = 0.1;
  in.load_pressure_Pa = 1e6;
  EXPECT_EQ(ehs::param::check(in), "");
  in.time_s = std::nan("");
  EXPECT_EQ(ehs::param::check(in), "time_s: must be finite (got nan)");
  in.time_s = 0.0;
  in.load_pressure_Pa = HUGE_VAL;
  EXPECT_EQ(ehs::param::check(in, "input."), "input.load_pressure_Pa: must be finite (NaN = not measured) (got inf)");
}

}  // namespace

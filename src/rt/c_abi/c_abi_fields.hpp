// SPDX-License-Identifier: BSD-3-Clause
// Internal to the C ABI (ehs_rt.h): which described parts of each C++ parameter struct make each
// C params struct (and the input struct, AxisInput), and the C name of every field. One walk, read by two consumers:
//   - tools/gen_c_abi.cpp, which writes the C declarations (include/ehs/rt/ehs_rt_params.h, with
//     each field's unit, rule and meaning) and the mapping table (src/rt/c_abi/c_abi_table.inc);
//   - src/rt/c_api.cpp, which maps C <-> C++ by walking the same descriptions against that table.
// A field added to a described struct (describe(), beside the struct) appears here without an
// edit: regenerate (tools/gen_c_abi.cpp) and it is appended at the end of its C struct.
//
// C names: prefix + the described name, except the renamed ones below (the names of the first
// ABI, which carried the unit in the name where the scenario key does not).
// Standard library only (the generator is built from the rt headers alone).
#pragma once

#include <span>
#include <string>
#include <string_view>

#include "ehs/model/describe.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/rt/conventional_backstepping.hpp"
#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/ladrc.hpp"
#include "ehs/rt/pid.hpp"

namespace ehs::rt::c_abi {

/// A described name whose C name differs from prefix + name.
struct Rename {
  std::string_view described;
  std::string_view c_name;
};

inline constexpr Rename kPlantNames[] = {
    {"m", "m_kg"},     {"k", "k_N_per_m"},   {"b", "b_Ns_per_m"},          {"Ap", "Ap_m2"},
    {"beta_e", "beta_e_Pa"}, {"Vt", "Vt_m3"}, {"Cil", "Cil_m5_per_Ns"},    {"Cel", "Cel_m5_per_Ns"},
    {"w", "w_m"},      {"rho", "rho_kg_per_m3"}, {"kv", "kv_m_per_mA"},     {"Ps", "Ps_Pa"},
};
inline constexpr Rename kReferenceNames[] = {{"type", "kind"}};
inline constexpr Rename kBacksteppingNames[] = {{"pressure", "pressure_source"}};

/// Forwards a described struct's fields to V under their C names.
template <class V>
class CNames {
 public:
  CNames(V& v, std::string_view prefix, std::span<const Rename> renames) : v_(v), prefix_(prefix), renames_(renames) {}

  void number(double& x, const param::Info& i, const param::Range& r) { v_.number(x, named(i), r); }
  template <class Int>
  void integer(Int& x, const param::Info& i, const param::Range& r) {
    v_.integer(x, named(i), r);
  }
  void flag(bool& b, const param::Info& i) { v_.flag(b, named(i)); }
  template <class E>
  void choice(E& e, const param::Info& i, const param::Choices<E>& c) {
    v_.choice(e, named(i), c);
  }
  template <class Sub>
  void inline_fields(Sub& sub) {
    param::describe(sub, *this);
  }
  // No section, text or keyword: a C struct is flat and holds numbers only (a use fails to compile).

 private:
  param::Info named(const param::Info& i) {
    std::string_view n = i.name;
    for (const auto& r : renames_) {
      if (r.described == n) n = r.c_name;
    }
    name_.assign(prefix_);
    name_ += n;
    return {name_, i.unit, i.doc};
  }
  V& v_;
  std::string_view prefix_;
  std::span<const Rename> renames_;
  std::string name_;
};

/// The fields of a described sub-struct, named prefix + name.
template <class V, class Sub>
void block(V& v, Sub& sub, std::string_view prefix = {}, std::span<const Rename> renames = {}) {
  CNames<V> named(v, prefix, renames);
  param::describe(sub, named);
}

/// The proposed controller's discrete HGESO (C names observer_*): its bandwidth or the gains Lc.
template <class V>
void observer_fields(V& v, DiscreteHgesoParams& o) {
  using namespace param;
  v.number(o.bandwidth_rad_s,
           {"observer_bandwidth_rad_s", "rad/s", "discrete HGESO: all error eigenvalues at exp(-bandwidth Ts)"},
           positive());
  static constexpr const char* kLc[] = {"observer_Lc1", "observer_Lc2", "observer_Lc3", "observer_Lc4"};
  for (int k = 0; k < 4; ++k) {
    v.number(o.gains[static_cast<std::size_t>(k)],
             {kLc[k], "-", "discrete HGESO gain Lc (all four NaN = designed from observer_bandwidth_rad_s)"},
             finite("NaN = designed"));
  }
}

/// (72)'s options besides the gains, as a described struct.
struct BacksteppingOptions {
  ConventionalBacksteppingParams& p;
  template <class V>
  void describe(V& v) {
    describe_backstepping_options(v, p.velocity_filter_rad_s, p.pressure_source, p.observer.bandwidth_rad_s);
  }
};

// ---- the C params structs, in the order of their parts -------------------------------------

/// ehs_rt_params: the proposed controller (55) + (13) with the discrete HGESO.
template <class V>
void describe_c(HgesoControllerParams& p, V& v) {
  using namespace param;
  block(v, p.plant, {}, kPlantNames);
  block(v, p.gains);
  observer_fields(v, p.observer);
  describe_sampled_law(v, p.kappa, p.law_lead_samples);
  block(v, p.reference, "reference_", kReferenceNames);
  block(v, p.axis);
  describe_input_gain_factor(v, p.input_gain_factor);
}

/// ehs_rt_backstepping_params: the baseline (72).
template <class V>
void describe_c(ConventionalBacksteppingParams& p, V& v) {
  using namespace param;
  block(v, p.plant, {}, kPlantNames);
  block(v, p.gains);
  BacksteppingOptions options{p};
  block(v, options, {}, kBacksteppingNames);
  block(v, p.reference, "reference_", kReferenceNames);
  block(v, p.axis);
}

/// ehs_rt_pid_params.
template <class V>
void describe_c(PidControllerParams& p, V& v) {
  block(v, p.pid);
  block(v, p.reference, "reference_", kReferenceNames);
  block(v, p.axis);
}

/// ehs_rt_ladrc_params.
template <class V>
void describe_c(LadrcControllerParams& p, V& v) {
  block(v, p.plant, {}, kPlantNames);
  block(v, p.ladrc);
  block(v, p.reference, "reference_", kReferenceNames);
  block(v, p.axis);
}

/// Any other controller's params struct, by the members' conventional names: the plant (if it
/// has one; the C names of ehs_rt_params), its law's own section (`law`, unprefixed), the
/// reference (reference_*) and the axis. A controller whose Params is built this way needs no
/// code here (controller_rows.hpp, CAbi).
template <class P, class V>
  requires requires(P& p) {
    p.law;
    p.reference;
    p.axis;
  }
void describe_c(P& p, V& v) {
  if constexpr (requires { p.plant; }) block(v, p.plant, {}, kPlantNames);
  block(v, p.law);
  block(v, p.reference, "reference_", kReferenceNames);
  block(v, p.axis);
}

/// ehs_rt_input: one sample's input, its C names the described names (no prefix, no renames:
/// the walk does not allocate, so ehs_rt_step uses it).
template <class V>
void describe_c(AxisInput& in, V& v) {
  in.describe(v);
}

/// The C type of a field: double for numbers, int for integers, flags and choices.
enum class CType { Double, Int };

/// One row of the generated mapping table: the C field of the walk's i-th field.
struct Slot {
  const char* c_name;
  std::size_t offset;
  CType type;
};

}  // namespace ehs::rt::c_abi

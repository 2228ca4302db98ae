// SPDX-License-Identifier: BSD-3-Clause
// C ABI (ehs_rt.h) over every sampled controller of the core. No exception crosses the boundary.
// The C<->C++ mapping of the params structs and of the input struct walks the C++ structs'
// descriptions (c_abi_fields.hpp) against the generated table (c_abi_table.inc).
#include "ehs/rt/ehs_rt.h"
#include "ehs/version.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <memory>
#include <new>
#include <span>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

#include "c_abi_map.hpp"
#include "ehs/rt/conventional_backstepping.hpp"  // ehs_rt_default_backstepping_params' variants
#include "ehs/rt/tunable_controller.hpp"

using ehs::rt::Status;

static_assert(EHS_RT_OK == static_cast<int>(Status::Ok));
static_assert(EHS_RT_SATURATED == static_cast<int>(Status::Saturated));
static_assert(EHS_RT_RECOVERED == static_cast<int>(Status::Recovered));
static_assert(EHS_RT_LATE_SAMPLE == static_cast<int>(Status::LateSample));
static_assert(EHS_RT_EARLY_SAMPLE == static_cast<int>(Status::EarlySample));
static_assert(EHS_RT_DISABLED == static_cast<int>(Status::Disabled));
static_assert(EHS_RT_NON_FINITE_POSITION == static_cast<int>(Status::NonFinitePosition));
static_assert(EHS_RT_OUT_OF_STROKE == static_cast<int>(Status::OutOfStroke));
static_assert(EHS_RT_TIME_NOT_ADVANCING == static_cast<int>(Status::TimeNotAdvancing));
static_assert(EHS_RT_NON_FINITE_PRESSURE == static_cast<int>(Status::NonFinitePressure));
static_assert(EHS_RT_NON_FINITE_COMMAND == static_cast<int>(Status::NonFiniteCommand));
static_assert(EHS_RT_TIME_JUMP == static_cast<int>(Status::TimeJump));
static_assert(EHS_RT_MAX_DIAGNOSTICS == ehs::rt::kMaxDiagnostics);

/// The handle: the controller, and its run-time parameter interface kept at create (so that the
/// update functions and ehs_rt_params_pending need no query of the controller's class).
struct ehs_rt_controller {
  template <class P>
  static constexpr char kTag = 0;  ///< &kTag<P> names the parameter type P
  std::unique_ptr<ehs::rt::AxisController> impl;
  ehs::rt::Tunable* tunable = nullptr;  ///< impl's TunableController<P> (null: none)
  const void* params_tag = nullptr;     ///< &kTag<P> of that P
};

namespace {

using namespace ehs::rt::c_abi::detail;
using ehs::rt::c_abi::CType;
using ehs::rt::c_abi::Slot;

void write_error(char* err, std::size_t n, const char* msg) {
  if (err == nullptr || n == 0) return;
  std::snprintf(err, n, "%s", msg);
}

/// struct_size against the struct's first version (rules 1, 4), for create and update.
ehs_rt_status check_size(std::size_t struct_size, std::size_t min_size, char* err, std::size_t err_size) {
  if (struct_size < min_size) {
    const std::string m = "struct_size: must be at least " + std::to_string(min_size) +
                          " (the first version of the struct; set it to sizeof the struct) (got " +
                          std::to_string(struct_size) + ")";
    write_error(err, err_size, m.c_str());
    return EHS_RT_BAD_STRUCT_SIZE;
  }
  return EHS_RT_OK;
}

/// The common checks of every create function: pointers and struct_size (rules 1, 4).
template <class CStruct>
ehs_rt_status check_args(const CStruct* p, ehs_rt_controller** out, std::size_t min_size, char* err,
                         std::size_t err_size) {
  if (out != nullptr) *out = nullptr;
  if (p == nullptr || out == nullptr) {
    write_error(err, err_size, "ehs_rt_create: params and out must not be NULL");
    return EHS_RT_NULL_ARGUMENT;
  }
  return check_size(p->struct_size, min_size, err, err_size);
}

/// ehs_rt_step's copy of the input struct: per field, where it is in ehs_rt_input and in AxisInput,
/// from one walk of AxisInput's description against the generated table (SlotWalk checks names
/// and types). Made once, at the first create; the hot path then copies without walking.
struct InputCopy {
  struct Field {
    std::size_t c_offset, cpp_offset;
    bool flag;  // C int -> bool
  };
  std::array<Field, 16> fields{};
  std::size_t count = 0;
  std::string error;  // empty if the table matches the description
};

class PlanInput : public SlotWalk {
 public:
  PlanInput(ehs::rt::AxisInput& base, InputCopy& plan)
      : SlotWalk(slots_of(static_cast<const ehs_rt_input*>(nullptr))), base_(base), plan_(plan) {}
  void number(double& x, const ehs::param::Info& i, const ehs::param::Range&) { add(next(i, CType::Double), &x, false); }
  void flag(bool& b, const ehs::param::Info& i) { add(next(i, CType::Int), &b, true); }
  template <class Int>
  void integer(Int&, const ehs::param::Info& i, const ehs::param::Range&) {
    unsupported(i);
  }
  template <class E>
  void choice(E&, const ehs::param::Info& i, const ehs::param::Choices<E>&) {
    unsupported(i);
  }

 private:
  void add(const Slot* s, const void* field, bool flag) {
    if (s == nullptr) return;
    if (plan_.count == plan_.fields.size()) {
      if (error.empty()) error = "ehs_rt: the input struct has more fields than InputCopy holds";
      return;
    }
    const auto at = static_cast<std::size_t>(static_cast<const unsigned char*>(field) -
                                             reinterpret_cast<const unsigned char*>(&base_));
    plan_.fields[plan_.count++] = {s->offset, at, flag};
  }
  void unsupported(const ehs::param::Info& i) {
    if (error.empty()) error = "ehs_rt: input field " + std::string(i.name) + " is neither a number nor a flag";
  }
  ehs::rt::AxisInput& base_;
  InputCopy& plan_;
};

const InputCopy& input_copy() {
  static const InputCopy plan = [] {
    InputCopy p;
    ehs::rt::AxisInput base;
    PlanInput walk(base, p);
    ehs::rt::c_abi::describe_c(base, walk);
    p.error = walk.error.empty() && !walk.complete() ? "ehs_rt: the C ABI table of ehs_rt_input is stale" : walk.error;
    return p;
  }();
  return plan;
}

/// Every create function: the pointers and struct_size (rules 1, 4), the C struct read into the
/// C++ one (rule 3), validation, construction; no exception crosses the boundary.
template <class Controller, class Params, class CStruct>
ehs_rt_status create(const CStruct* cp, std::size_t min_size, ehs_rt_controller** out, char* err,
                     std::size_t err_size, Params p = {}) {
  if (auto s = check_args(cp, out, min_size, err, err_size); s != EHS_RT_OK) return s;
  try {
    // The input's copy plan, made (and its table checked) here, before any ehs_rt_step.
    if (const std::string& e = input_copy().error; !e.empty()) {
      write_error(err, err_size, e.c_str());
      return EHS_RT_INVALID_PARAMS;
    }
    if (const std::string e = params_from_c(*cp, p); !e.empty()) {
      write_error(err, err_size, e.c_str());
      return EHS_RT_INVALID_PARAMS;
    }
    if (const std::string e = p.validate(); !e.empty()) {
      write_error(err, err_size, e.c_str());
      return EHS_RT_INVALID_PARAMS;
    }
    auto* c = new ehs_rt_controller;
    try {
      auto impl = std::make_unique<Controller>(p);
      if constexpr (std::is_base_of_v<ehs::rt::TunableController<Params>, Controller>) {
        c->tunable = static_cast<ehs::rt::TunableController<Params>*>(impl.get());
        c->params_tag = &ehs_rt_controller::kTag<Params>;
      }
      c->impl = std::move(impl);
    } catch (...) {
      delete c;
      throw;
    }
    *out = c;
  } catch (const std::bad_alloc&) {
    write_error(err, err_size, "ehs_rt_create: out of memory");
    return EHS_RT_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    write_error(err, err_size, e.what());
    return EHS_RT_INVALID_PARAMS;
  }
  write_error(err, err_size, "");
  return EHS_RT_OK;
}

// ---- Parameters at run time (ehs_rt.h, the block "Parameters at run time") ------------------
// The C struct is read as ehs_rt_create_* reads it (params_from_c: fields beyond struct_size keep
// their defaults, enumerations checked), then validated and derived outside the real-time path.

/// The common part: arguments, the controller's type (its TunableController<Params>, kept at
/// create), validation and publication.
template <class Params, class CStruct>
ehs_rt_status rt_update(ehs_rt_controller* ctl, const CStruct* cp, std::size_t min_size, char* err,
                        std::size_t err_size, const char* type_name) {
  if (ctl == nullptr || cp == nullptr) {
    write_error(err, err_size, "ehs_rt_update: controller and params must not be NULL");
    return EHS_RT_NULL_ARGUMENT;
  }
  if (auto s = check_size(cp->struct_size, min_size, err, err_size); s != EHS_RT_OK) return s;
  try {
    if (ctl->tunable == nullptr || ctl->params_tag != &ehs_rt_controller::kTag<Params>) {
      const std::string m = std::string("ehs_rt_update: the controller is not a ") + type_name +
                            " controller (use the update function of its own type)";
      write_error(err, err_size, m.c_str());
      return EHS_RT_INVALID_PARAMS;
    }
    // The tag says that tunable is the TunableController<Params> base of the controller.
    auto* target = static_cast<ehs::rt::TunableController<Params>*>(ctl->tunable);
    Params p;
    if (const std::string pre = params_from_c(*cp, p); !pre.empty()) {
      write_error(err, err_size, pre.c_str());
      return EHS_RT_INVALID_PARAMS;
    }
    const ehs::rt::ParamsUpdate r = target->prepare_params(p);
    write_error(err, err_size, r.message.c_str());
    if (r.result == ehs::rt::ParamsUpdate::Result::Busy) return EHS_RT_PARAMS_PENDING;
    return r.accepted() ? EHS_RT_OK : EHS_RT_INVALID_PARAMS;
  } catch (const std::bad_alloc&) {
    write_error(err, err_size, "ehs_rt_update: out of memory");
    return EHS_RT_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    write_error(err, err_size, e.what());
    return EHS_RT_INVALID_PARAMS;
  }
}

}  // namespace

extern "C" {

uint32_t ehs_rt_abi_version(void) { return EHS_RT_ABI_VERSION; }

const char* ehs_rt_library_version(void) { return EHS_VERSION_STRING; }

void ehs_rt_default_backstepping_params(ehs_rt_backstepping_params* out, ehs_rt_backstepping_variant variant) {
  if (out == nullptr) return;
  ehs::rt::ConventionalBacksteppingParams p;
  if (variant == EHS_RT_BACKSTEPPING_1KHZ) p = ehs::rt::sampled_1khz_variant(p);
  if (variant == EHS_RT_BACKSTEPPING_TUNED) p = ehs::rt::tuned_1khz_variant(p);
  params_to_c(p, *out);
}

void ehs_rt_default_input(ehs_rt_input* out) {
  if (out != nullptr) params_to_c(ehs::rt::AxisInput{}, *out);
}

ehs_rt_status ehs_rt_step(ehs_rt_controller* ctl, const ehs_rt_input* in, ehs_rt_output* out) {
  const bool out_ok = out != nullptr && out->struct_size >= EHS_RT_OUTPUT_MIN_SIZE;
  ehs_rt_status bad = EHS_RT_OK;
  if (ctl == nullptr || in == nullptr || out == nullptr) {
    bad = EHS_RT_NULL_ARGUMENT;
  } else if (in->struct_size < EHS_RT_INPUT_MIN_SIZE || !out_ok) {
    bad = EHS_RT_BAD_STRUCT_SIZE;
  }
  if (bad != EHS_RT_OK) {
    if (out != nullptr) {
      const std::size_t n = out->struct_size < sizeof *out ? out->struct_size : sizeof *out;
      const std::size_t keep = out->struct_size;
      if (n >= EHS_RT_OUTPUT_MIN_SIZE) {
        std::memset(out, 0, n);
        out->struct_size = keep;
        out->status = bad;
      }
    }
    return bad;
  }
  // The fields within struct_size (rule 3); the others keep AxisInput's "not given". The plan was
  // made (and checked against the table) at create: plain copies, no allocation.
  ehs::rt::AxisInput p;
  const auto* c = reinterpret_cast<const unsigned char*>(in);
  auto* d = reinterpret_cast<unsigned char*>(&p);
  const InputCopy& plan = input_copy();
  for (std::size_t k = 0; k < plan.count; ++k) {
    const InputCopy::Field& f = plan.fields[k];
    if (f.flag) {
      int v = 0;
      if (!present(in->struct_size, f.c_offset, sizeof v)) continue;
      std::memcpy(&v, c + f.c_offset, sizeof v);
      const bool b = v != 0;
      std::memcpy(d + f.cpp_offset, &b, sizeof b);
    } else if (present(in->struct_size, f.c_offset, sizeof(double))) {
      std::memcpy(d + f.cpp_offset, c + f.c_offset, sizeof(double));
    }
  }
  ehs::rt::AxisOutput ao;
  const Status s = ctl->impl->step(p, ao);
  out->current_mA = ao.current_mA;
  out->reference_m = ao.reference_m;
  for (int i = 0; i < 4; ++i) out->z_hat[i] = ao.z_hat[i];
  out->k_d = ao.k_d;
  out->status = static_cast<ehs_rt_status>(static_cast<int>(s));
  for (std::size_t i = 0; i < ehs::rt::kMaxDiagnostics; ++i) {
    if (present(out->struct_size, offsetof(ehs_rt_output, diagnostics) + i * sizeof(double), sizeof(double))) {
      out->diagnostics[i] = ao.diagnostics[i];
    }
  }
  return out->status;
}

void ehs_rt_reset(ehs_rt_controller* c) {
  if (c != nullptr) c->impl->reset();
}

void ehs_rt_destroy(ehs_rt_controller* c) { delete c; }

const char* ehs_rt_status_name(ehs_rt_status s) {
  // The setup codes (below -99); the others are ehs::rt::Status's (static_asserts at the top).
  switch (s) {
    case EHS_RT_INVALID_PARAMS: return "invalid_params";
    case EHS_RT_NULL_ARGUMENT: return "null_argument";
    case EHS_RT_OUT_OF_MEMORY: return "out_of_memory";
    case EHS_RT_BAD_STRUCT_SIZE: return "bad_struct_size";
    case EHS_RT_PARAMS_PENDING: return "params_pending";
    default: return ehs::rt::status_name(static_cast<Status>(static_cast<int>(s)));
  }
}

int ehs_rt_diagnostic_count(const ehs_rt_controller* c) {
  return c == nullptr ? 0 : static_cast<int>(c->impl->diagnostics().size());
}
const char* ehs_rt_diagnostic_name(const ehs_rt_controller* c, int i) {
  if (c == nullptr || i < 0 || i >= ehs_rt_diagnostic_count(c)) return "";
  return c->impl->diagnostics()[static_cast<std::size_t>(i)].name.data();  // literals: NUL-terminated
}
const char* ehs_rt_diagnostic_unit(const ehs_rt_controller* c, int i) {
  if (c == nullptr || i < 0 || i >= ehs_rt_diagnostic_count(c)) return "";
  return c->impl->diagnostics()[static_cast<std::size_t>(i)].unit.data();
}

int ehs_rt_params_pending(const ehs_rt_controller* ctl) {
  return ctl != nullptr && ctl->tunable != nullptr && ctl->tunable->params_pending() ? 1 : 0;
}

}  // extern "C"

// Each controller's ehs_rt_default_*_params, ehs_rt_create*, ehs_rt_update_*_params (declared
// extern "C" in ehs_rt_params.h): generated from the registry's rows over create() and rt_update().
#include "c_abi_functions.inc"


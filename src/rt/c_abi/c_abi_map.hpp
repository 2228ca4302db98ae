// SPDX-License-Identifier: BSD-3-Clause
// Internal to the C ABI (ehs_rt.h, ehs_config.h): the C <-> C++ mapping of the params structs
// and of the input struct (ehs_rt_input <-> AxisInput), walking the C++ structs' descriptions (c_abi_fields.hpp) against the generated table
// (c_abi_table.inc). Used by src/rt/c_api.cpp and by the configuration library's C ABI
// (src/config/c_api.cpp), so the mapping exists once. Standard library only.
#pragma once

#include <cstddef>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>

#include "c_abi_fields.hpp"
#include "ehs/rt/ehs_rt.h"

namespace ehs::rt::c_abi::detail {

#include "c_abi_table.inc"



/// True if the field at `offset` of `size` bytes lies within the client's struct_size (rule 3).
inline bool present(std::size_t struct_size, std::size_t offset, std::size_t size) { return offset + size <= struct_size; }

/// Walks a C++ params struct's descriptions (describe_c) and visits, for its i-th field, the C
/// field of slots[i]. A table that does not match the walk (not regenerated) is an error.
class SlotWalk {
 public:
  explicit SlotWalk(std::span<const Slot> slots) : slots_(slots) {}
  /// The slot of the next field, after checking its name and C type.
  const Slot* next(const ehs::param::Info& i, CType type) {
    const Slot* s = index_ < slots_.size() ? &slots_[index_] : nullptr;
    ++index_;
    if (s == nullptr || i.name != s->c_name || s->type != type) {
      if (error.empty()) error = "ehs_rt: the C ABI table is stale at " + std::string(i.name) + " (regenerate with ehs_gen_c_abi)";
      return nullptr;
    }
    return s;
  }
  [[nodiscard]] bool complete() const { return index_ == slots_.size(); }
  std::string error;

 private:
  std::span<const Slot> slots_;
  std::size_t index_ = 0;
};

/// C -> C++: every field that lies within the client's struct_size (rule 3); an int given for an
/// enumeration is checked against its described values first.
class FromC : public SlotWalk {
 public:
  FromC(const void* c, std::size_t struct_size, std::span<const Slot> slots)
      : SlotWalk(slots), c_(static_cast<const unsigned char*>(c)), size_(struct_size) {}
  void number(double& x, const ehs::param::Info& i, const ehs::param::Range&) { read(i, CType::Double, x); }
  template <class Int>
  void integer(Int& x, const ehs::param::Info& i, const ehs::param::Range&) {
    int v = 0;
    if (read(i, CType::Int, v)) x = static_cast<Int>(v);
  }
  void flag(bool& b, const ehs::param::Info& i) {
    int v = 0;
    if (read(i, CType::Int, v)) b = v != 0;
  }
  template <class E>
  void choice(E& e, const ehs::param::Info& i, const ehs::param::Choices<E>& c) {
    int v = 0;
    if (!read(i, CType::Int, v)) return;
    if (c.name_of(static_cast<E>(v)) != nullptr) {
      e = static_cast<E>(v);
    } else if (error.empty()) {
      std::string rule;
      for (const auto& [name, value] : c.items) {
        rule += (rule.empty() ? "" : ", ") + std::to_string(static_cast<int>(value)) + " (" + name + ")";
      }
      error = std::string(i.name) + ": must be one of " + rule + " (got " + std::to_string(v) + ")";
    }
  }

 private:
  template <class T>
  bool read(const ehs::param::Info& i, CType type, T& out) {
    const Slot* s = next(i, type);
    if (s == nullptr || !present(size_, s->offset, sizeof(T))) return false;
    std::memcpy(&out, c_ + s->offset, sizeof(T));
    return true;
  }
  const unsigned char* c_;
  std::size_t size_;
};

/// C++ -> C: every field (the defaults of ehs_rt_default_*).
class ToC : public SlotWalk {
 public:
  ToC(void* c, std::span<const Slot> slots) : SlotWalk(slots), c_(static_cast<unsigned char*>(c)) {}
  void number(double& x, const ehs::param::Info& i, const ehs::param::Range&) { write(i, CType::Double, x); }
  template <class Int>
  void integer(Int& x, const ehs::param::Info& i, const ehs::param::Range&) {
    write(i, CType::Int, static_cast<int>(x));
  }
  void flag(bool& b, const ehs::param::Info& i) { write(i, CType::Int, b ? 1 : 0); }
  template <class E>
  void choice(E& e, const ehs::param::Info& i, const ehs::param::Choices<E>&) {
    write(i, CType::Int, static_cast<int>(e));
  }

 private:
  template <class T>
  void write(const ehs::param::Info& i, CType type, const T& v) {
    if (const Slot* s = next(i, type)) std::memcpy(c_ + s->offset, &v, sizeof(T));
  }
  unsigned char* c_;
};

/// Fills a C struct (params or input) from the C++ one: zeroed, struct_size = sizeof, every
/// described field.
template <class CStruct, class Params>
void params_to_c(Params p, CStruct& c) {
  std::memset(&c, 0, sizeof c);
  c.struct_size = sizeof c;
  ToC w(&c, slots_of(&c));
  ehs::rt::c_abi::describe_c(p, w);
}

/// Reads a C struct (params or input) into the C++ one (fields beyond struct_size keep p's
/// defaults); returns the first problem (an enumeration value out of range, a stale table), or
/// empty. Allocates only to write a problem.
template <class CStruct, class Params>
std::string params_from_c(const CStruct& c, Params& p) {
  FromC r(&c, c.struct_size, slots_of(&c));
  ehs::rt::c_abi::describe_c(p, r);
  if (r.error.empty() && !r.complete()) r.error = "ehs_rt: the C ABI table is stale (regenerate with ehs_gen_c_abi)";
  return r.error;
}

/// Lists the fields of a walk: f(slot, cpp_field_address, value as double).
template <class F>
class SlotLister : public SlotWalk {
 public:
  SlotLister(std::span<const Slot> s, F& fn) : SlotWalk(s), f_(fn) {}
  void number(double& x, const param::Info& i, const param::Range&) { emit(i, CType::Double, &x, x); }
  template <class Int>
  void integer(Int& x, const param::Info& i, const param::Range&) {
    emit(i, CType::Int, &x, static_cast<double>(x));
  }
  void flag(bool& b, const param::Info& i) { emit(i, CType::Int, &b, b ? 1.0 : 0.0); }
  template <class E>
  void choice(E& e, const param::Info& i, const param::Choices<E>&) {
    emit(i, CType::Int, &e, static_cast<double>(static_cast<int>(e)));
  }

 private:
  void emit(const param::Info& i, CType t, const void* address, double value) {
    if (const Slot* s = next(i, t)) f_(*s, address, value);
  }
  F& f_;
};

/// Visits every field of a C params struct with the C++ field it maps (for listings: ehs export).
template <class CStruct, class Params, class F>
void for_each_c_field(Params& p, F&& f) {
  SlotLister<std::remove_reference_t<F>> l(slots_of(static_cast<const CStruct*>(nullptr)), f);
  describe_c(p, l);
}

}  // namespace ehs::rt::c_abi::detail

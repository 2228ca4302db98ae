// SPDX-License-Identifier: BSD-3-Clause
// The configuration library's C ABI (ehs_config.h) and the translation of a configuration into
// the C parameter structs of ehs_rt.h (c_params.hpp). No exception crosses the boundary.
#include "ehs/config/ehs_config.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <new>
#include <type_traits>
#include <utility>

#include "c_abi_map.hpp"  // the C ABI internals (ehs_c_abi_internal, src/rt/c_abi/)
#include "ehs/config/c_params.hpp"

namespace ehs::config {
namespace {

// Where each described field of an object lives, with its key and unit.
using AddressMap = std::map<const void*, std::pair<std::string, std::string>>;
class Addresses {
 public:
  Addresses(std::string prefix, AddressMap& m) : prefix_(std::move(prefix)), m_(m) {}
  void number(const double& x, const param::Info& i, const param::Range&) { add(&x, i); }
  template <class Int>
  void integer(const Int& x, const param::Info& i, const param::Range&) { add(&x, i); }
  void flag(const bool& x, const param::Info& i) { add(&x, i); }
  template <class E>
  void choice(const E& x, const param::Info& i, const param::Choices<E>&) { add(&x, i); }
  void text(const std::string& x, const param::Info& i, param::TextRule) { add(&x, i); }
  void keyword(const std::string& x, const param::Info& i, const param::Names&) { add(&x, i); }
  template <class Sub>
  void section(Sub& sub, const param::Info& i) {
    Addresses inner(prefix_ + std::string(i.name) + ".", m_);
    param::describe(sub, inner);
  }
  template <class Sub>
  void inline_fields(Sub& sub) { param::describe(sub, *this); }

 private:
  void add(const void* p, const param::Info& i) { m_[p] = {prefix_ + std::string(i.name), std::string(i.unit)}; }
  std::string prefix_;
  AddressMap& m_;
};
template <class T>
void walk(const T& obj, const std::string& prefix, AddressMap& m) {
  Addresses a(prefix, m);
  param::describe(obj, a);
}

// The fields of the C++ struct that are not described there: their configuration field.
void extras(const rt::HgesoControllerParams& p, const ControllerConfig& c, AddressMap& pm, const AddressMap& cm) {
  walk(p.plant, "plant.", pm);
  walk(p.gains, "controller.", pm);
  pm[&p.kappa] = cm.at(&c.controller.kappa);
  pm[&p.law_lead_samples] = cm.at(&c.controller.law_lead_samples);
  pm[&p.input_gain_factor] = cm.at(&c.controller.input_gain_factor);
  pm[&p.observer.bandwidth_rad_s] = cm.at(&c.observer.bandwidth_rad_s);
}
void extras(const rt::ConventionalBacksteppingParams& p, const ControllerConfig& c, AddressMap& pm,
            const AddressMap& cm) {
  walk(p.plant, "plant.", pm);
  walk(p.gains, "backstepping.", pm);
  pm[&p.velocity_filter_rad_s] = cm.at(&c.backstepping.velocity_filter_rad_s);
  pm[&p.pressure_source] = {"backstepping.pressure (0 = sensor, 1 = observer)", "-"};
  pm[&p.observer.bandwidth_rad_s] = cm.at(&c.backstepping.observer_bandwidth_rad_s);
}
void extras(const rt::PidControllerParams& p, const ControllerConfig&, AddressMap& pm, const AddressMap&) {
  walk(p.pid, "pid.", pm);
  pm[&p.pid.anti_windup].first += " (0 = none, 1 = back-calculation, 2 = conditional integration)";
}
void extras(const rt::LadrcControllerParams& p, const ControllerConfig&, AddressMap& pm, const AddressMap&) {
  walk(p.plant, "plant.", pm);
  walk(p.ladrc, "ladrc.", pm);
}

/// The own section of the first registry row whose Params is P ("" if none).
template <class P, class... R>
constexpr std::string_view law_section(rows::List<R...>) {
  std::string_view name;
  (
      [&] {
        if constexpr (std::is_same_v<typename R::Params, P> && rows::kHasOwnSection<R>) {
          if (name.empty()) name = R::section.name;
        }
      }(),
      ...);
  return name;
}
/// A Params struct of the conventional members (c_abi_fields.hpp's generic describe_c): the
/// plant's keys, and its law's under the row's own section.
template <class P>
  requires requires(const P& p) { p.law; }
void extras(const P& p, const ControllerConfig&, AddressMap& pm, const AddressMap&) {
  if constexpr (requires { p.plant; }) walk(p.plant, "plant.", pm);
  walk(p.law, std::string(law_section<P>(rows::Registry{})) + ".", pm);
}

std::string c_literal(double x) {
  if (std::isnan(x)) return "NAN";
  if (std::isinf(x)) return x > 0 ? "INFINITY" : "-INFINITY";
  std::string s = param::format_number(x);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

// Each controller parameter struct's C struct and create function: generated from the
// registry's rows (tools/gen_c_abi.cpp). The fields come from the C ABI's own mapping
// (src/rt/c_abi/c_abi_map.hpp: the descriptions against the generated table).
template <class P>
struct CStructOf;
#include "c_abi_config.inc"

template <class P>
typename CStructOf<P>::type to_c_struct(const P& p) {
  typename CStructOf<P>::type c;
  rt::c_abi::detail::params_to_c(p, c);
  return c;
}

template <class P>
void fill(const P& params, const AddressMap& pm, CParams& out) {
  out.struct_name = CStructOf<P>::name;
  out.create_function = CStructOf<P>::create_function;
  P& p = const_cast<P&>(params);  // the walk only reads; pm is keyed by these fields' addresses
  rt::c_abi::detail::for_each_c_field<typename CStructOf<P>::type>(
      p, [&](const rt::c_abi::Slot& s, const void* address, double value) {
        const bool dbl = s.type == rt::c_abi::CType::Double;
        CField f{dbl ? "double" : "int", s.c_name, dbl ? c_literal(value) : std::to_string(static_cast<int>(value)), "-",
                 "(no scenario key)"};
        if (const auto it = pm.find(address); it != pm.end()) {
          f.key = it->second.first;
          f.unit = it->second.second;
        }
        out.fields.push_back(std::move(f));
      });
}

template <class P>
ehs_rt_status create_c(const P& p, ehs_rt_controller** out, char* err, std::size_t n) {
  const auto c = to_c_struct(p);
  return CStructOf<P>::create(&c, out, err, n);
}

void write_error(char* err, std::size_t n, const char* msg) {
  if (err == nullptr || n == 0) return;
  std::snprintf(err, n, "%s", msg);
}

template <class Parse>
ehs_rt_status create_from(const char* text, ehs_rt_controller** out, char* err, std::size_t err_size, Parse parse) {
  if (out != nullptr) *out = nullptr;
  if (text == nullptr || out == nullptr) {
    write_error(err, err_size, "ehs_config_create: text and out must not be NULL");
    return EHS_RT_NULL_ARGUMENT;
  }
  try {
    const ControllerConfig c = parse(std::string_view(text));
    return create_through_c_abi(c, out, err, err_size);
  } catch (const ConfigError& e) {
    write_error(err, err_size, e.what());
    return EHS_RT_INVALID_PARAMS;
  } catch (const std::bad_alloc&) {
    write_error(err, err_size, "ehs_config_create: out of memory");
    return EHS_RT_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    write_error(err, err_size, e.what());
    return EHS_RT_INVALID_PARAMS;
  }
}

}  // namespace

CParams c_params(const ControllerConfig& c) {
  AddressMap cm;
  walk(c, "", cm);
  CParams out;
  std::visit(
      [&](const auto& p) {
        AddressMap pm;
        walk(p.reference, "reference.", pm);
        walk(p.axis, "axis.", pm);
        extras(p, c, pm, cm);
        pm[&p.reference.kind].first += " (0 = sine, 1 = smoothed step: ehs_rt_reference_kind)";
        if constexpr (requires { p.observer.gains; }) {
          for (std::size_t i = 0; i < 4; ++i) {
            static const char* kLc[] = {"Lc1", "Lc2", "Lc3", "Lc4"};
            pm[&p.observer.gains[i]] = {std::string("discrete HGESO gain ") + kLc[i] +
                                            " (NaN = designed from the observer bandwidth)",
                                        "-"};
          }
        }
        fill(p, pm, out);
      },
      controller_params(c));
  return out;
}

ehs_rt_status create_through_c_abi(const ControllerConfig& c, ehs_rt_controller** out, char* err,
                                   std::size_t err_size) {
  return std::visit([&](const auto& p) { return create_c(p, out, err, err_size); }, controller_params(c));
}

}  // namespace ehs::config

extern "C" {

ehs_rt_status ehs_config_create_from_toml(const char* text, ehs_rt_controller** out, char* err, size_t err_size) {
  return ehs::config::create_from(text, out, err, err_size,
                                  [](std::string_view t) { return ehs::config::parse_toml(t); });
}

ehs_rt_status ehs_config_create_from_json(const char* text, ehs_rt_controller** out, char* err, size_t err_size) {
  return ehs::config::create_from(text, out, err, err_size,
                                  [](std::string_view t) { return ehs::config::parse_json(t); });
}

}  // extern "C"

// SPDX-License-Identifier: BSD-3-Clause
// The registry of sampled controllers: one row type per controller.type, in registry order
// (Registry below). Adding a controller is its rt files and one row here; everything else is
// derived from the rows:
//  - ehs::scenario's registry (src/scenario/controllers.cpp): the values of controller.type, the factory,
//    the validation of a scenario, `ehs compare`'s default list, the key reference;
//  - a controller's own scenario section (Row::Section, named in Row::section): the configuration
//    holds it (ControllerConfig::section<T>(), so the scenario too) and describes it after the named sections;
//  - this library: the controllers it creates are the rows that name a C ABI struct (Row::c_abi;
//    ControllerParams, kControllerTypes), the own sections of the others are skipped
//    (kSimulationOnlySections), their controller.type refused;
//  - the C ABI: tools/gen_c_abi.cpp writes each named struct's C declarations and functions, their
//    definitions in the rt library and this library's translation (CAbi below).
// The rows live here, beside the configuration library's sections, because both the scenario
// (ehs::scenario, above) and this library read them; they use the rt core and the section templates of
// controller_sections.hpp only. A row's params() is a template over the section holder (a
// Scenario or a ControllerConfig).
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <utility>
#include <variant>

#include "ehs/config/controller_sections.hpp"
#include "ehs/rt/p_velocity_ff.hpp"

namespace ehs::config::rows {

/// A row's rt types, and what it may leave out: no own section, sampled mode only, not compared
/// by default.
/// A row's C ABI (ehs_rt.h): its params struct and the symbols tools/gen_c_abi.cpp generates for
/// it: the struct's declaration, ehs_rt_default_SYMBOL_params, ehs_rt_create_SYMBOL and
/// ehs_rt_update_SYMBOL_params (an empty symbol: ehs_rt_default_params, ehs_rt_create,
/// ehs_rt_update_params), their definitions in the rt library and the configuration library's
/// translation into the struct. A row with `static constexpr CAbi c_abi{...}` is created by this
/// library too. Rows may share a struct (the variants of (72)); the first row in registry order
/// names it. The struct's fields: describe_c() of its Params (src/rt/c_abi/c_abi_fields.hpp; a
/// Params struct of the members plant (optional), law, reference and axis needs no code there).
struct CAbi {
  std::string_view c_struct;  ///< e.g. "ehs_rt_pid_params"
  std::string_view symbol;    ///< e.g. "pid"
  std::string_view header;    ///< the rt header that declares Controller and Params
  std::string_view what;      ///< one line for the C declarations
  bool default_function = true;  ///< false: ehs_rt_default_* is written by hand (ehs_rt.h)
};

template <class C, class P>
struct Row {
  using Controller = C;
  using Params = P;
  /// The controller's own scenario section, if it has one (and `static constexpr param::Info section`).
  using Section = void;
  static constexpr bool continuous = false;        ///< also runs in sim.mode = "continuous"
  static constexpr bool default_compared = false;  ///< in `ehs compare`'s default list
};
// A row also has: name (the controller.type value), label (its name in figures: metrics.json's
// controller_label, ehs.plot), doc (one line for `ehs keys`), sections (the
// scenario sections its parameters come from), params (a static callable: its Params from a
// section holder) and, if some rule holds only while it runs, `template <class S> static
// std::string check_selected(const S&)` (empty if valid).

struct Proposed : Row<rt::HgesoBacksteppingController, rt::HgesoControllerParams> {
  static constexpr std::string_view name = "proposed",
                                    sections = "controller, observer, plant, reference, axis";
  static constexpr std::string_view label = "proposed (55) + HGESO";
  static constexpr std::string_view doc =
      "the paper's method: discrete HGESO (38) + backstepping (55) with the nonlinear gain (13)";
  static constexpr bool continuous = true, default_compared = true;
  static constexpr CAbi c_abi{"ehs_rt_params", "", "ehs/rt/hgeso_controller.hpp",
                              "the proposed controller: (55) + (13) gains, the discrete HGESO, the bound (k3 + k_d) Ts <= kappa"};
  static constexpr auto params = [](const auto& s) -> Params { return proposed_params(s); };
};

/// The three forms of the baseline (72).
struct BacksteppingRow : Row<rt::ConventionalBackstepping, rt::ConventionalBacksteppingParams> {
  static constexpr std::string_view sections = "backstepping, plant, reference, axis";
  /// One struct for the three forms; its ehs_rt_default_backstepping_params takes the variant.
  static constexpr CAbi c_abi{"ehs_rt_backstepping_params", "backstepping", "ehs/rt/conventional_backstepping.hpp",
                              "the baseline (72) (defaults: the printed variant)", false};
  /// The scenario's rule while it runs: the measured load pressure needs the simulated sensor.
  template <class S>
  static std::string check_selected(const S& s) {
    if (s.backstepping.pressure == rt::PressureSource::Sensor && !s.sensors.pressure.enabled) {
      const std::string type = "controller.type = \"" + s.controller.type + "\"";
      return "backstepping.pressure: \"sensor\" needs sensors.pressure.enabled = true for " + type +
             " (or use \"observer\")";
    }
    return {};
  }
};
struct Backstepping : BacksteppingRow {
  static constexpr std::string_view name = "backstepping", doc = "the baseline (72) with the printed gains";
  static constexpr std::string_view label = "backstepping (72)";
  static constexpr bool default_compared = true;
  static constexpr auto params = [](const auto& s) -> Params { return backstepping_params(s); };
};
struct Backstepping1kHz : BacksteppingRow {
  static constexpr std::string_view name = "backstepping_1khz",
                                    doc = "(72) for a 1 kHz loop: k2b = 1500, velocity filter 300 rad/s";
  static constexpr std::string_view label = "backstepping (72), 1 kHz variant";
  static constexpr auto params = [](const auto& s) -> Params {
    return rt::sampled_1khz_variant(backstepping_params(s));
  };
};
struct BacksteppingTuned : BacksteppingRow {
  static constexpr std::string_view name = "backstepping_tuned",
                                    doc = "(72) for a 1 kHz loop with a working integral (also k0b = 1e5)";
  static constexpr std::string_view label = "backstepping (72), tuned";
  static constexpr auto params = [](const auto& s) -> Params {
    return rt::tuned_1khz_variant(backstepping_params(s));
  };
};

struct Pid : Row<rt::PidController, rt::PidControllerParams> {
  static constexpr std::string_view name = "pid", doc = "PID with a filtered derivative and anti-windup",
                                    sections = "pid, reference, axis";
  static constexpr std::string_view label = "PID";
  static constexpr bool default_compared = true;
  static constexpr CAbi c_abi{"ehs_rt_pid_params", "pid", "ehs/rt/pid.hpp", "PID; the output limit is +-rated_current_mA"};
  static constexpr auto params = [](const auto& s) -> Params { return pid_params(s); };
};

struct Ladrc : Row<rt::LadrcController, rt::LadrcControllerParams> {
  static constexpr std::string_view name = "ladrc",
                                    doc = "linear ADRC of order 1-3 (discrete current-estimator ESO)",
                                    sections = "ladrc, plant, reference, axis";
  static constexpr std::string_view label = "LADRC";
  static constexpr bool default_compared = true;
  static constexpr CAbi c_abi{"ehs_rt_ladrc_params", "ladrc", "ehs/rt/ladrc.hpp", "linear ADRC of order 1..3"};
  static constexpr auto params = [](const auto& s) -> Params { return ladrc_params(s); };
};

struct PVelocityFf : Row<rt::PVelocityFfController, rt::PVelocityFfControllerParams> {
  static constexpr std::string_view name = "p_vff", sections = "p_vff, plant, reference, axis";
  static constexpr std::string_view label = "P + velocity feed-forward";
  static constexpr std::string_view doc =
      "P + velocity feedforward through the nominal flow gain (the industrial position loop)";
  using Section = rt::PVelocityFfParams;
  static constexpr param::Info section{"p_vff", "-", "baseline P + velocity feedforward, docs/baselines.md"};
  static constexpr CAbi c_abi{"ehs_rt_p_vff_params", "p_vff", "ehs/rt/p_velocity_ff.hpp",
                              "P + velocity feedforward through the nominal flow gain"};
  static constexpr auto params = [](const auto& s) -> Params {
    return {s.axis, s.plant, s.template section<Section>(), s.reference};
  };
};

template <class... R>
struct List {};
/// Every row, in registry order.
using Registry = List<Proposed, Backstepping, Backstepping1kHz, BacksteppingTuned, Pid, Ladrc, PVelocityFf>;

// ---- derived from the rows ----

template <class R>
inline constexpr bool kHasOwnSection = !std::is_void_v<typename R::Section>;

/// True if this library creates the row's controller: the row names a C ABI struct (c_abi).
template <class R>
inline constexpr bool kHasCStruct = requires { R::c_abi; };

/// The Params of the rows with a C ABI struct, each once, in registry order.
template <class Out, class... R>
struct CParamsOf;
template <class... P>
struct CParamsOf<std::variant<P...>> {
  using type = std::variant<P...>;
};
template <class... P, class R, class... Rest>
struct CParamsOf<std::variant<P...>, R, Rest...> {
  static constexpr bool add = kHasCStruct<R> && !(std::is_same_v<typename R::Params, P> || ...);
  using type = typename CParamsOf<std::conditional_t<add, std::variant<P..., typename R::Params>, std::variant<P...>>,
                                  Rest...>::type;
};
template <class L>
struct ControllerParamsOf;
template <class... R>
struct ControllerParamsOf<List<R...>> {
  using type = typename CParamsOf<std::variant<>, R...>::type;
};

/// The rows' own sections, in registry order (an empty placeholder for a row without one).
template <class L>
struct OwnSections;
template <class... R>
struct OwnSections<List<R...>> {
  struct None {};
  template <class X>
  using SectionOf = std::conditional_t<kHasOwnSection<X>, typename X::Section, None>;
  std::tuple<SectionOf<R>...> items;

  template <class T>
  [[nodiscard]] T& get() noexcept {
    return std::get<T>(items);
  }
  template <class T>
  [[nodiscard]] const T& get() const noexcept {
    return std::get<T>(items);
  }
  /// v.section(...) of each own section (called from the holder's describe()).
  template <class Self, class V>
  static void describe(Self& self, V& v) {
    walk(self, v, std::index_sequence_for<R...>{});
  }

 private:
  template <class Self, class V, std::size_t... I>
  static void walk(Self& self, V& v, std::index_sequence<I...>) {
    (walk_one<std::tuple_element_t<I, std::tuple<R...>>>(v, std::get<I>(self.items)), ...);
  }
  template <class X, class V, class T>
  static void walk_one(V& v, T& section) {
    if constexpr (kHasOwnSection<X>) v.section(section, X::section);
  }
};

/// The names Sel picks from the rows, in registry order: Sel::keep<R>, Sel::name<R>().
template <class Sel, class... R>
constexpr auto select_names(List<R...>) {
  std::array<std::string_view, (std::size_t{Sel::template keep<R>} + ... + 0)> out{};
  std::size_t n = 0;
  (
      [&] {
        if constexpr (Sel::template keep<R>) out[n++] = Sel::template name<R>();
      }(),
      ...);
  return out;
}
struct CreatedHere {
  template <class R>
  static constexpr bool keep = kHasCStruct<R>;
  template <class R>
  static constexpr std::string_view name() {
    return R::name;
  }
};
struct SkippedHere {
  template <class R>
  static constexpr bool keep = kHasOwnSection<R> && !kHasCStruct<R>;
  template <class R>
  static constexpr std::string_view name() {
    return R::section.name;
  }
};

}  // namespace ehs::config::rows

namespace ehs::config {

/// The parameters of one rt controller: the Params of the rows with a C ABI struct.
using ControllerParams = rows::ControllerParamsOf<rows::Registry>::type;

/// The controllers this library creates (the rows with a C ABI struct), in registry order.
inline constexpr auto kControllerTypes = rows::select_names<rows::CreatedHere>(rows::Registry{});
/// The own sections of the registry's controllers that have no C ABI struct: a scenario file's
/// sections that this library skips (their controller.type is refused).
inline constexpr auto kSimulationOnlySections = rows::select_names<rows::SkippedHere>(rows::Registry{});

inline std::span<const std::string_view> controller_types() noexcept { return kControllerTypes; }

}  // namespace ehs::config

// SPDX-License-Identifier: BSD-3-Clause
// TunableController<Params>: the interface of a controller whose parameters change at run time
// (docs/realtime-core.md, "Parameters at run time"). A host that holds a controller by its
// interface (the C ABI, ehs_rt.h) reaches prepare_params() and params_pending() through it, with
// one virtual call and no knowledge of the controller's class.
//
//   prepare_params(p)   NOT real-time (may allocate, never throws): validates p and publishes
//                       the derived settings for the next step() (sampled_controller.hpp)
//   params_pending()    real-time safe: true from an accepted prepare_params() until the step()
//                       that takes it
//
// Tunable is the part that does not depend on the parameter type (params_pending), so a host can
// ask it of any tunable controller; TunableController<Params> adds prepare_params for one type.
// Every law of SampledController with run-time parameters derives from TunableController<its
// Params> and declares EHS_RT_RUNTIME_PARAMS_HOOKS(Params), which implements both.
// Real-time core: standard library only.
#pragma once

#include <string>

namespace ehs::rt {

/// The answer of prepare_params() (the header comment of sampled_controller.hpp).
struct ParamsUpdate {
  enum class Result {
    Accepted,  ///< published: takes effect at the start of the next step()
    Refused,   ///< invalid or not changeable at run time; the running parameters are kept
    Busy,      ///< a change prepared earlier has not been taken by step() yet; nothing changed
  };
  Result result = Result::Accepted;
  std::string message;  ///< why not accepted: names the field, the rule and the value
  [[nodiscard]] bool accepted() const noexcept { return result == Result::Accepted; }
};

/// The part of the run-time parameter interface that does not depend on the parameter type.
class Tunable {
 public:
  virtual ~Tunable() = default;
  /// True from an accepted prepare_params() until the step() that takes it. Real-time safe.
  [[nodiscard]] virtual bool params_pending() const noexcept = 0;

 protected:
  Tunable() = default;
  Tunable(const Tunable&) = default;
  Tunable& operator=(const Tunable&) = default;
};

/// Run-time parameters of type P (header comment).
template <class P>
class TunableController : public Tunable {
 public:
  using Params = P;
  /// NOT real-time: validates p and publishes it for the next step(); never throws.
  virtual ParamsUpdate prepare_params(const P& p) = 0;

 protected:
  TunableController() = default;
  TunableController(const TunableController&) = default;
  TunableController& operator=(const TunableController&) = default;
};

}  // namespace ehs::rt

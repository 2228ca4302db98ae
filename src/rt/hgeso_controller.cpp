#include "ehs/rt/hgeso_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ehs::rt {

namespace {

DiscreteHgesoParams observer_params(const HgesoControllerParams& p) {
  DiscreteHgesoParams o;
  o.sample_time_s = p.sample_time_s;
  o.bandwidth_rad_s = p.observer_bandwidth_rad_s;
  o.gains = p.observer_gains;
  return o;
}

SampleGuardParams guard_params(const HgesoControllerParams& p) {
  SampleGuardParams g;
  g.sample_time_s = p.sample_time_s;
  g.stroke_m = p.stroke_m;
  g.rated_current_mA = p.rated_current_mA;
  g.fault_decay_s = p.fault_decay_s;
  g.reinit_after_faults = p.reinit_after_faults;
  g.pressure_used = false;
  return g;
}

/// Throws on invalid parameters; used in the member initialiser list so that no member is
/// built from unchecked settings.
const HgesoControllerParams& checked(const HgesoControllerParams& p) {
  if (const std::string err = p.validate(); !err.empty()) throw std::invalid_argument(err);
  return p;
}

}  // namespace

std::string HgesoControllerParams::validate() const {
  if (std::string e = plant.validate("plant."); !e.empty()) return e;
  if (std::string e = gains.validate("gains."); !e.empty()) return e;
  if (std::string e = reference.validate("reference."); !e.empty()) return e;
  if (!std::isfinite(sample_time_s) || sample_time_s <= 0.0) return "sample_time_s: must be finite and > 0";
  // The observer's own rules, reported with this struct's field names.
  if (std::string e = observer_params(*this).validate(model::derive_coefficients(plant)); !e.empty()) {
    for (auto pos = e.find("observer."); pos != std::string::npos; pos = e.find("observer.", pos)) {
      e[pos + 8] = '_';  // observer.gains -> observer_gains, the field of this struct
    }
    return e;
  }
  if (std::string e = guard_params(*this).validate(); !e.empty()) return e;
  if (!std::isfinite(kappa) || kappa <= 0.0 || kappa > 1.0) {
    return "kappa: must be in (0, 1] (bound (k3 + k_d) Ts <= kappa on the nonlinear gain)";
  }
  if (!std::isfinite(law_lead_samples) || law_lead_samples < 0.0 || law_lead_samples > 2.0) {
    return "law_lead_samples: must be in [0, 2] (sample periods)";
  }
  return {};
}

double HgesoControllerParams::kd_bound_rad_s() const noexcept {
  const double rule = std::max(0.0, kappa / sample_time_s - gains.k3);
  return std::min(rule, gains.kd_max_rad_s);
}

HgesoBacksteppingController::HgesoBacksteppingController(const HgesoControllerParams& params)
    : p_(checked(params)),
      c_(model::derive_coefficients(p_.plant)),
      gains_(p_.gains),
      reference_(p_.reference),
      observer_(c_, observer_params(p_), p_.law_lead_samples),
      guard_(guard_params(p_)) {
  gains_.kd_max_rad_s = p_.kd_bound_rad_s();
}

void HgesoBacksteppingController::reset() noexcept {
  guard_.reset();
  observer_.initialise(0.0);
  u_applied_mA_ = 0.0;
}

Status HgesoBacksteppingController::step(const AxisInput& in, AxisOutput& out) noexcept {
  const Status s = guard_.check(in);
  if (is_error(s)) {
    // The observer only predicts over the period that has just ended (if it has started).
    if (!guard_.first_sample()) observer_.predict(u_applied_mA_);
    u_applied_mA_ = guard_.safe_output();
    out.current_mA = u_applied_mA_;
    const auto& z = observer_.state();
    for (std::size_t i = 0; i < 4; ++i) out.z_hat[i] = guard_.first_sample() ? 0.0 : z[i];
    out.k_d = 0.0;
    out.reference_m = std::isfinite(in.time_s) ? reference_.at(in.time_s).r : 0.0;
    out.status = s;
    return s;
  }
  if (guard_.first_sample() || guard_.needs_reinit()) {
    observer_.initialise(in.position_m);
  } else {
    observer_.update(in.position_m, u_applied_mA_);
    const auto& z = observer_.state();
    if (!(std::isfinite(z[0]) && std::isfinite(z[1]) && std::isfinite(z[2]) && std::isfinite(z[3]))) {
      observer_.initialise(in.position_m);  // cannot happen with validated gains; never keep NaN
    }
  }
  const ReferenceSample ref = reference_.at(in.time_s + p_.law_lead_samples * p_.sample_time_s);
  const BacksteppingTerms t = backstepping_law(c_, gains_, observer_.predict_ahead(u_applied_mA_), ref);
  double u = t.u_mA;
  const Status sat = guard_.saturate(u);
  guard_.accept(u);
  u_applied_mA_ = u;

  out.current_mA = u;
  out.reference_m = p_.law_lead_samples > 0.0 ? reference_.at(in.time_s).r : ref.r;
  const auto& z = observer_.state();
  for (std::size_t i = 0; i < 4; ++i) out.z_hat[i] = z[i];
  out.k_d = t.k_d;
  // Recovered takes precedence over Ok/Saturated; NonFiniteCommand over everything.
  out.status = (s == Status::Recovered && !is_error(sat)) ? s : sat;
  return out.status;
}

}  // namespace ehs::rt

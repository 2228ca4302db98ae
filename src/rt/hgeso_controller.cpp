// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/hgeso_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ehs/rt/plausibility.hpp"

namespace ehs::rt {

namespace {

constexpr DiagnosticInfo kDiagnostics[] = {
    {"z1_hat", "m", "observer estimate of the position z1 = x1"},
    {"z2_hat", "m/s", "observer estimate of the velocity z2"},
    {"z3_hat", "m/s^2", "observer estimate of the acceleration z3"},
    {"z4_hat", "m/s^3", "observer estimate of the lumped disturbance d (extended state)"},
    {"k_d", "rad/s", "nonlinear gain (13) used, after the sampled bound (0 on a rejected sample)"},
};

}  // namespace

std::string HgesoControllerParams::validate() const {
  if (std::string e = axis.validate("axis."); !e.empty()) return e;
  if (std::string e = plant.validate("plant."); !e.empty()) return e;
  {
    param::Checker factor;
    describe_input_gain_factor(factor, input_gain_factor);
    if (!factor.error.empty()) return factor.error;
  }
  if (std::string e = check_model_coefficients(model_plant()); !e.empty()) return e;
  if (std::string e = check_joint_rules(plant, axis.rated_current_mA); !e.empty()) return e;
  if (std::string e = gains.validate("controller."); !e.empty()) return e;
  if (std::string e = reference.validate("reference."); !e.empty()) return e;
  if (std::string e = observer.validate(model::derive_coefficients(model_plant()), axis.sample_time_s); !e.empty())
    return e;
  param::Checker sampled;
  describe_sampled_law(sampled, kappa, law_lead_samples);
  return sampled.error;
}

double HgesoControllerParams::kd_bound_rad_s() const noexcept {
  const double rule = std::max(0.0, kappa / axis.sample_time_s - gains.k3);
  return std::min(rule, gains.kd_max_rad_s);
}

HgesoBacksteppingController::HgesoBacksteppingController(const HgesoControllerParams& params)
    : SampledController(checked(params).axis, false, params.reference),
      p_(params),
      c_(model::derive_coefficients(p_.model_plant())),
      gains_(p_.gains),
      observer_(c_, p_.observer, p_.axis.sample_time_s, p_.law_lead_samples) {
  gains_.kd_max_rad_s = p_.kd_bound_rad_s();
}

std::string HgesoBacksteppingController::law_prepare(const HgesoControllerParams& p) {
  prepared_.p = p;
  prepared_.c = model::derive_coefficients(p.model_plant());
  prepared_.gains = p.gains;
  prepared_.gains.kd_max_rad_s = p.kd_bound_rad_s();
  prepared_.observer.emplace(prepared_.c, p.observer, p.axis.sample_time_s, p.law_lead_samples);
  return {};
}

void HgesoBacksteppingController::law_adopt() noexcept {
  p_ = prepared_.p;
  c_ = prepared_.c;
  gains_ = prepared_.gains;
  observer_.adopt_design(*prepared_.observer);  // the estimate is kept, the design is new
}

std::span<const DiagnosticInfo> HgesoBacksteppingController::diagnostics() const noexcept { return kDiagnostics; }

void HgesoBacksteppingController::law_reset() noexcept {
  observer_.initialise(0.0);
  k_d_ = 0.0;
}

void HgesoBacksteppingController::initialise(const AxisInput& in) noexcept { observer_.initialise(in.position_m); }

void HgesoBacksteppingController::observe(const AxisInput& in, double u_applied_mA, double interval_s) noexcept {
  observer_.predict_over(u_applied_mA, interval_s);  // the actual interval (late/early samples)
  observer_.correct(in.position_m);
  const auto& z = observer_.state();
  if (!(std::isfinite(z[0]) && std::isfinite(z[1]) && std::isfinite(z[2]) && std::isfinite(z[3]))) {
    observer_.initialise(in.position_m);  // cannot happen with validated gains; never keep NaN
  }
}

void HgesoBacksteppingController::predict_only(double u_applied_mA) noexcept {
  observer_.predict(u_applied_mA);
  k_d_ = 0.0;
}

LawCommand HgesoBacksteppingController::command(const AxisInput&, const Setpoint& sp, double u_applied_mA) noexcept {
  const ReferenceSample ref = sp.ahead(p_.law_lead_samples * p_.axis.sample_time_s);
  const BacksteppingTerms t = backstepping_law(c_, gains_, observer_.predict_ahead(u_applied_mA), ref);
  k_d_ = t.k_d;
  return {t.u_mA, false, t.k_d};
}

void HgesoBacksteppingController::write_diagnostics(double* d) const noexcept {
  const auto& z = observer_.state();
  for (std::size_t i = 0; i < 4; ++i) d[i] = z[i];
  d[4] = k_d_;
}

}  // namespace ehs::rt

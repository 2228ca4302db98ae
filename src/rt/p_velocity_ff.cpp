// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/p_velocity_ff.hpp"

#include <cmath>

#include "ehs/model/normal_form.hpp"
#include "ehs/rt/plausibility.hpp"

namespace ehs::rt {

std::string PVelocityFfControllerParams::validate(std::string_view law_prefix) const {
  if (auto m = axis.validate("axis."); !m.empty()) return m;
  if (auto m = plant.validate("plant."); !m.empty()) return m;
  if (auto m = check_joint_rules(plant, axis.rated_current_mA); !m.empty()) return m;
  if (auto m = law.validate(law_prefix); !m.empty()) return m;
  if (auto m = reference.validate("reference."); !m.empty()) return m;
  return {};
}

namespace {
constexpr DiagnosticInfo kDiagnostics[] = {
    {"v_cmd", "m/s", "commanded piston velocity kp (r - y) + kff r' + kaff r''"},
    {"K_v", "m/s per mA", "flow gain of valve and cylinder used for the current"},
};
}  // namespace

PVelocityFfController::PVelocityFfController(const PVelocityFfControllerParams& params)
    : SampledController(checked(params).axis, false, params.reference),
      p_(params),
      c_(model::derive_coefficients(params.plant)) {}

std::span<const DiagnosticInfo> PVelocityFfController::diagnostics() const noexcept { return kDiagnostics; }

std::string PVelocityFfController::law_prepare(const PVelocityFfControllerParams& p) {
  prepared_ = p;
  prepared_c_ = model::derive_coefficients(p.plant);  // outside the real-time path
  return {};
}

void PVelocityFfController::law_adopt() noexcept {
  p_ = prepared_;
  c_ = prepared_c_;
}

void PVelocityFfController::law_reset() noexcept { v_cmd_ = gain_ = 0.0; }
void PVelocityFfController::initialise(const AxisInput&) noexcept {}
void PVelocityFfController::observe(const AxisInput&, double, double) noexcept {}
void PVelocityFfController::predict_only(double) noexcept { v_cmd_ = gain_ = 0.0; }

LawCommand PVelocityFfController::command(const AxisInput& in, const Setpoint& sp, double) noexcept {
  const ReferenceSample& r = sp.now();
  v_cmd_ = p_.law.kp_1_s * (r.r - in.position_m) + p_.law.velocity_feedforward * r.rd +
           p_.law.acceleration_feedforward_s * r.rdd;
  double dp = c_.Ps;  // the pressure drop across the metering edges (6): Ps - sgn(u) P_L
  if (p_.law.flow_gain_at_load && std::isfinite(in.load_pressure_Pa)) {
    dp = model::valve_drop_Pa(c_, v_cmd_ >= 0.0 ? 1.0 : -1.0, in.load_pressure_Pa);
    const double floor = model::kMinValveDrop * c_.Ps;  // at or beyond supply: the model's floor
    if (!(dp > floor)) dp = floor;
  }
  gain_ = c_.bu * std::sqrt(dp) / c_.h2;
  return {v_cmd_ / gain_, false, 0.0};
}

void PVelocityFfController::write_diagnostics(double* d) const noexcept {
  d[0] = v_cmd_;
  d[1] = gain_;
}

}  // namespace ehs::rt

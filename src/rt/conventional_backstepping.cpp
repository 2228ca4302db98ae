// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/rt/conventional_backstepping.hpp"

#include <cmath>
#include <stdexcept>

#include "ehs/rt/plausibility.hpp"

namespace ehs::rt {

ConventionalBacksteppingTerms conventional_backstepping_law(const model::Coefficients& c,
                                                            const ConventionalBacksteppingGains& g,
                                                            const ConventionalBacksteppingState& x,
                                                            const ReferenceSample& ref) noexcept {
  ConventionalBacksteppingTerms t;
  const double a4FL = c.inv_m * g.load_force_N;
  t.accel = -c.a1 * x.x1 - c.a2 * x.x2 + c.a3 * x.x3 - a4FL;
  t.e1 = ref.r - x.x1;
  const double de1 = ref.rd - x.x2;
  const double dde1 = ref.rdd - t.accel;
  t.x2d = g.k1b * t.e1 + ref.rd + g.k0b * x.e0;
  t.e2 = t.x2d - x.x2;
  t.dx2d = g.k1b * de1 + ref.rdd + g.k0b * t.e1;  // [B1]
  const double ddx2d = g.k1b * dde1 + ref.rddd + g.k0b * de1;
  t.x3d = (g.k2b * t.e2 + t.dx2d + c.a1 * x.x1 + c.a2 * x.x2 + a4FL + t.e1) / c.a3;
  t.e3 = t.x3d - x.x3;
  t.dx3d = (g.k2b * (t.dx2d - t.accel) + ddx2d + c.a1 * x.x2 + c.a2 * t.accel + de1) / c.a3;  // [B2]
  t.numerator = g.k3b * t.e3 + t.dx3d + c.h2 * x.x2 + c.h3 * x.x3 + c.a3 * t.e2;
  const double drop = model::valve_drop_Pa(c, model::sgn(t.numerator), x.x3);
  const double floor = model::kMinValveDrop * c.Ps;
  t.u_mA = t.numerator / (c.bu * std::sqrt(drop > floor ? drop : floor));  // (72)
  return t;
}

std::string ConventionalBacksteppingParams::validate() const {
  if (auto m = axis.validate("axis."); !m.empty()) return m;
  if (auto m = plant.validate("plant."); !m.empty()) return m;
  if (auto m = check_joint_rules(plant, axis.rated_current_mA); !m.empty()) return m;
  if (auto m = gains.validate("backstepping."); !m.empty()) return m;
  if (auto m = check_compensated_load(plant, gains.load_force_N); !m.empty()) return m;
  if (auto m = reference.validate("reference."); !m.empty()) return m;
  if (!std::isfinite(velocity_filter_rad_s) || velocity_filter_rad_s < 0.0)
    return "backstepping.velocity_filter_rad_s: must be finite and >= 0 (0 = off)";
  if (pressure_source == PressureSource::Observer) {
    if (auto m = observer.validate(model::derive_coefficients(plant), axis.sample_time_s); !m.empty()) return m;
  }
  return {};
}

ConventionalBacksteppingParams sampled_1khz_variant(ConventionalBacksteppingParams p) noexcept {
  p.gains.k2b = 1500.0;
  p.velocity_filter_rad_s = 300.0;
  return p;
}

ConventionalBacksteppingParams tuned_1khz_variant(ConventionalBacksteppingParams p) noexcept {
  p = sampled_1khz_variant(p);
  p.gains.k0b = 1.0e5;
  return p;
}

namespace {
constexpr DiagnosticInfo kDiagnostics[] = {
    {"x1", "m", "position (72) was evaluated at (the measurement)"},
    {"x2_hat", "m/s", "velocity estimate: the (filtered) difference of the sampled position"},
    {"x3_used", "Pa", "load pressure (72) used (sensor, or the HGESO estimate with the known load)"},
};
}  // namespace

ConventionalBackstepping::ConventionalBackstepping(const ConventionalBacksteppingParams& params)
    : SampledController(checked(params).axis, params.pressure_source == PressureSource::Sensor, params.reference),
      pressure_source_(params.pressure_source),
      p_(params),
      c_(model::derive_coefficients(p_.plant)),
      observer_(c_, p_.observer, p_.axis.sample_time_s) {}

std::string ConventionalBackstepping::law_prepare(const ConventionalBacksteppingParams& p) {
  if (p.pressure_source != pressure_source_) {
    return std::string("pressure_source: cannot change at run time (running with the ") +
           (pressure_source_ == PressureSource::Sensor ? "sensor" : "observer") + "; create a new controller)";
  }
  prepared_.p = p;
  prepared_.c = model::derive_coefficients(p.plant);
  prepared_.observer.emplace(prepared_.c, p.observer, p.axis.sample_time_s);
  return {};
}

void ConventionalBackstepping::law_adopt() noexcept {
  p_ = prepared_.p;
  c_ = prepared_.c;
  observer_.adopt_design(*prepared_.observer);  // the estimate is kept, the design is new
}

std::span<const DiagnosticInfo> ConventionalBackstepping::diagnostics() const noexcept { return kDiagnostics; }

void ConventionalBackstepping::law_reset() noexcept {
  observer_.initialise(0.0);
  terms_ = {};
  y_prev_ = v_filt_ = e0_ = dt_ = 0.0;
  x1_ = v_ = x3_ = 0.0;
}

void ConventionalBackstepping::initialise(const AxisInput& in) noexcept {
  y_prev_ = in.position_m;
  v_filt_ = 0.0;
  e0_ = 0.0;
  dt_ = 0.0;
  v_ = 0.0;
  if (p_.pressure_source == PressureSource::Observer) observer_.initialise(in.position_m);
}

void ConventionalBackstepping::observe(const AxisInput& in, double u_applied_mA, double interval_s) noexcept {
  const double y = in.position_m;
  if (p_.pressure_source == PressureSource::Observer) {
    observer_.predict_over(u_applied_mA, interval_s);  // the actual interval (late/early samples)
    observer_.correct(y);
  }
  dt_ = interval_s;
  const double v_raw = (y - y_prev_) / dt_;
  if (p_.velocity_filter_rad_s > 0.0) {
    v_filt_ += (1.0 - std::exp(-p_.velocity_filter_rad_s * dt_)) * (v_raw - v_filt_);
    v_ = v_filt_;
  } else {
    v_ = v_raw;
  }
  y_prev_ = y;
}

void ConventionalBackstepping::predict_only(double u_applied_mA) noexcept {
  if (p_.pressure_source == PressureSource::Observer) observer_.predict(u_applied_mA);
  x1_ = v_ = x3_ = 0.0;  // nothing was evaluated at this sample
}

LawCommand ConventionalBackstepping::command(const AxisInput& in, const Setpoint& sp, double) noexcept {
  const ReferenceSample& ref = sp.now();
  const double y = in.position_m;
  double x3 = in.load_pressure_Pa;
  if (p_.pressure_source == PressureSource::Observer) {
    const auto& z = observer_.state();
    x3 = model::load_pressure_from_z(c_, z[0], z[1], z[2]) + c_.inv_m * p_.gains.load_force_N / c_.a3;
  }
  e0_ += dt_ * (ref.r - y);
  terms_ = conventional_backstepping_law(c_, p_.gains, {y, v_, x3, e0_}, ref);
  x1_ = y;
  x3_ = x3;
  return {terms_.u_mA, false, 0.0};
}

void ConventionalBackstepping::write_diagnostics(double* d) const noexcept {
  d[0] = x1_;
  d[1] = v_;
  d[2] = x3_;
}

}  // namespace ehs::rt

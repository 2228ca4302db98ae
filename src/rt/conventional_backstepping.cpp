#include "ehs/rt/conventional_backstepping.hpp"

#include <cmath>
#include <stdexcept>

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
  const double drop = c.Ps - model::sgn(t.numerator) * x.x3;
  const double floor = model::kMinValveDrop * c.Ps;
  t.u_mA = t.numerator / (c.bu * std::sqrt(drop > floor ? drop : floor));  // (72)
  return t;
}

std::string ConventionalBacksteppingParams::validate() const {
  if (auto m = plant.validate("plant."); !m.empty()) return m;
  if (auto m = gains.validate("gains."); !m.empty()) return m;
  if (auto m = reference.validate("reference."); !m.empty()) return m;
  auto pos = [](double v) { return std::isfinite(v) && v > 0.0; };
  if (!pos(sample_time_s)) return "backstepping.sample_time_s: must be finite and > 0";
  if (!std::isfinite(velocity_filter_rad_s) || velocity_filter_rad_s < 0.0)
    return "backstepping.velocity_filter_rad_s: must be finite and >= 0 (0 = off)";
  SampleGuardParams g{sample_time_s, stroke_m, rated_current_mA, fault_decay_s, reinit_after_faults, false};
  if (auto m = g.validate(); !m.empty()) return "backstepping." + m;
  if (pressure_source == PressureSource::Observer) {
    DiscreteHgesoParams o = observer;
    o.sample_time_s = sample_time_s;
    if (auto m = o.validate(model::derive_coefficients(plant)); !m.empty()) return m;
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
ConventionalBacksteppingParams normalised(ConventionalBacksteppingParams p) {
  if (const auto m = p.validate(); !m.empty()) throw std::invalid_argument(m);
  p.observer.sample_time_s = p.sample_time_s;
  return p;
}
}  // namespace

ConventionalBackstepping::ConventionalBackstepping(const ConventionalBacksteppingParams& params)
    : p_(normalised(params)),
      c_(model::derive_coefficients(p_.plant)),
      reference_(p_.reference),
      observer_(c_, p_.observer),
      guard_(SampleGuardParams{p_.sample_time_s, p_.stroke_m, p_.rated_current_mA, p_.fault_decay_s,
                               p_.reinit_after_faults, p_.pressure_source == PressureSource::Sensor}) {}

void ConventionalBackstepping::reset() noexcept {
  guard_.reset();
  observer_.initialise(0.0);
  terms_ = {};
  y_prev_ = v_filt_ = e0_ = 0.0;
}

Status ConventionalBackstepping::step(const AxisInput& in, AxisOutput& out) noexcept {
  const bool use_observer = p_.pressure_source == PressureSource::Observer;
  const double u_prev = guard_.applied_current_mA();  // applied over the period that is ending
  const Status s = guard_.check(in);
  const ReferenceSample ref = reference_.at(std::isfinite(in.time_s) ? in.time_s : guard_.last_time_s());
  out.reference_m = ref.r;
  out.k_d = 0.0;
  out.z_hat[3] = 0.0;
  if (is_error(s)) {
    out.current_mA = guard_.safe_output();
    if (use_observer && !guard_.first_sample()) observer_.predict(u_prev);  // observers only predict
    out.status = s;
    return s;
  }
  const double y = in.position_m;
  const bool start = guard_.first_sample() || guard_.needs_reinit();
  double dt = guard_.last_interval_s();
  if (start) {
    y_prev_ = y;
    v_filt_ = 0.0;
    e0_ = 0.0;
    dt = 0.0;
    if (use_observer) observer_.initialise(y);
  } else if (use_observer) {
    observer_.update(y, u_prev);
  }
  double v = 0.0;
  if (!start) {
    const double v_raw = (y - y_prev_) / dt;
    if (p_.velocity_filter_rad_s > 0.0) {
      v_filt_ += (1.0 - std::exp(-p_.velocity_filter_rad_s * dt)) * (v_raw - v_filt_);
      v = v_filt_;
    } else {
      v = v_raw;
    }
  }
  y_prev_ = y;
  double x3 = in.load_pressure_Pa;
  if (use_observer) {
    const auto& z = observer_.state();
    x3 = model::load_pressure_from_z(c_, z[0], z[1], z[2]) + c_.inv_m * p_.gains.load_force_N / c_.a3;
  }
  e0_ += dt * (ref.r - y);
  terms_ = conventional_backstepping_law(c_, p_.gains, {y, v, x3, e0_}, ref);
  double u = terms_.u_mA;
  const Status sat = guard_.saturate(u);
  guard_.accept(u);
  out.current_mA = u;
  out.z_hat[0] = y;
  out.z_hat[1] = v;
  out.z_hat[2] = x3;
  out.status = s == Status::Recovered ? s : sat;
  return out.status;
}

}  // namespace ehs::rt

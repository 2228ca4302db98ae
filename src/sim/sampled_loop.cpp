// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/sim/sampled_loop.hpp"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "ehs/model/normal_form.hpp"

namespace ehs::sim {

std::string SampledIntegration::validate(std::string_view prefix) const {
  using param::format_number;
  using param::join;
  if (!(rel_tol > 0.0 && rel_tol < 1.0)) return join(prefix, "rel_tol") + ": must be in (0, 1) (got " + format_number(rel_tol) + ")";
  if (!(abs_tol > 0.0) || !std::isfinite(abs_tol)) {
    return join(prefix, "abs_tol") + ": must be finite and > 0 (got " + format_number(abs_tol) + ")";
  }
  if (!(initial_step_s > 0.0) || !std::isfinite(initial_step_s)) {
    return join(prefix, "initial_step_s") + ": must be finite and > 0 (got " + format_number(initial_step_s) + ")";
  }
  if (!std::isfinite(max_steps_per_s) || max_steps_per_s <= 0.0) {
    return join(prefix, "max_steps_per_s") + ": must be finite and > 0 (got " + format_number(max_steps_per_s) + ")";
  }
  if (std::isnan(max_wall_time_s) || max_wall_time_s <= 0.0) {
    return join(prefix, "max_wall_time_s") + ": must be > 0 (inf = none) (got " + format_number(max_wall_time_s) + ")";
  }
  return {};
}

std::string SampledLoopSpec::validate() const {
  using param::format_number;
  for (const std::string& e : {nominal.validate("nominal."), true_params.validate("true_params."),
                               friction.validate("friction."), load.validate("load."),
                               position_sensor.validate("position_sensor."), pressure_sensor.validate("pressure_sensor."),
                               valve_drive.validate("valve_drive."), spool.validate("spool."),
                               integration.validate("integration.")}) {
    if (!e.empty()) return e;
  }
  if (!std::isfinite(duration_s) || duration_s <= 0.0) return "duration_s: must be finite and > 0 (got " + format_number(duration_s) + ")";
  if (!std::isfinite(stroke_m) || stroke_m <= 0.0) return "stroke_m: must be finite and > 0 (got " + format_number(stroke_m) + ")";
  if (max_trace_rows < 1) return "max_trace_rows: must be >= 1 (got " + std::to_string(max_trace_rows) + ")";
  for (double v : x0) {
    if (!std::isfinite(v)) return "x0: must be finite";
  }
  if (std::abs(x0[0]) > stroke_m) return "x0: |x1(0)| must be <= stroke_m";
  if (delay_samples < 0 || delay_samples > kMaxDelaySamples) {
    return "delay_samples: must be in 0.." + std::to_string(kMaxDelaySamples) + " (got " + std::to_string(delay_samples) + ")";
  }
  if (auto e = true_plant.validate("true_plant."); !e.empty()) return e;
  if (auto e = two_chamber_problem(true_params, friction, load, true_plant); !e.empty()) return e;
  if (std::abs(x0[2]) >= true_params.Ps_Pa) return "x0: |P_L(0)| must be < the true plant's P_s";
  return {};
}

namespace {

/// The sample time against the run: finite, > 0, <= duration_s, and one TraceRow per sample within
/// max_trace_rows (the count is bounded before it is converted: no overflow).
void check_sample_time(const SampledLoopSpec& spec, double Ts) {
  if (!std::isfinite(Ts) || Ts <= 0.0 || Ts > spec.duration_s) {
    throw std::invalid_argument("the controller's sample_time_s: must be finite, > 0 and <= duration_s");
  }
  if (const double rows = std::floor(spec.duration_s / Ts + 1e-9) + 1.0;
      !(rows <= static_cast<double>(spec.max_trace_rows))) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "the controller's sample_time_s: duration_s / sample_time_s = %.6g / %.6g gives %.6g "
                  "samples, more than max_trace_rows = %lld (lengthen the sample time, shorten duration_s or "
                  "raise max_trace_rows)",
                  spec.duration_s, Ts, rows, static_cast<long long>(spec.max_trace_rows));
    throw std::invalid_argument(buf);
  }
}

/// The trace row of sample t: the plant's state x, the command u, the true normal form z and the
/// controller's output.
TraceRow trace_row(double t, const PlantState& x, double u, const std::array<double, 4>& z, const rt::AxisInput& in,
                   const rt::AxisOutput& out) {
  TraceRow r;
  r.t = t;
  r.x1d = out.reference_m;
  r.x1 = x[0];
  r.x2 = x[1];
  r.x3 = x[2];
  r.u = u;
  r.z1 = z[0];
  r.z2 = z[1];
  r.z3 = z[2];
  r.z4 = z[3];
  r.z1_hat = out.z_hat[0];
  r.z2_hat = out.z_hat[1];
  r.z3_hat = out.z_hat[2];
  r.z4_hat = out.z_hat[3];
  r.k_d = out.k_d;
  r.y = in.position_m;
  return r;
}

/// The true normal form at t_k, with d relative to the coil current u (the observer's view) when the
/// spool's current i differs from it.
std::array<double, 4> true_normal_form(const SampledPlant& plant, const PlantState& x, double u, double i, double t,
                                       const model::Coefficients& nominal) {
  std::array<double, 4> z = plant.two_chamber() ? plant.normal_form(i, nominal) : plant.plant().normal_form(x, i, t, nominal);
  if (i != u) {
    z[3] += model::beta(nominal, z[0], z[1], z[2], model::sgn(i)) * i -
            model::beta(nominal, z[0], z[1], z[2], model::sgn(u)) * u;
  }
  return z;
}

void add_plant_stats(const RunStats& s, RunStats& out) {
  out.steps = s.steps;
  out.rejected_steps = s.rejected_steps;
  out.rhs_evaluations = s.rhs_evaluations;
}

}  // namespace

RunResult simulate_sampled(const SampledLoopSpec& spec, rt::AxisController& controller, const Recording& recording) {
  if (auto e = spec.validate(); !e.empty()) throw std::invalid_argument(e);
  const double Ts = controller.sample_time_s();
  check_sample_time(spec, Ts);
  SampledPlant plant(spec);
  const model::Coefficients nominal = model::derive_coefficients(spec.nominal);
  GaussianNoise position_noise(stream_seed(spec.seed, 0));
  GaussianNoise pressure_noise(stream_seed(spec.seed, 1));
  const bool noisy_position = spec.position_sensor.noise_std_m > 0.0;
  const bool noisy_pressure = spec.pressure_sensor.noise_std_Pa > 0.0;

  const auto n_samples = static_cast<std::size_t>(std::floor(spec.duration_s / Ts + 1e-9));
  RunResult result;
  const std::size_t every = recording.true_normal_form ? recording.trace_every : 0;
  if (every > 0) result.trace.reserve(n_samples / every + 1);
  if (recording.sink != nullptr) recording.sink->begin(0.0, static_cast<double>(n_samples) * Ts);
  controller.reset();
  // The commands on their way to the valve: one sample under computation_delay, plus the
  // fieldbus's delay_samples (0 before the first arrives).
  const std::size_t delay = (spec.computation_delay ? 1u : 0u) + static_cast<std::size_t>(spec.delay_samples);
  std::vector<double> pipe(delay, 0.0);
  std::size_t head = 0;
  // The position sensor's low-pass (sensors.position.filter_Hz), discretised at Ts.
  const double filter_pole =
      spec.position_sensor.filter_Hz > 0.0 ? std::exp(-2.0 * std::numbers::pi * spec.position_sensor.filter_Hz * Ts) : 0.0;
  double x_filtered = plant.state()[0];

  for (std::size_t k = 0; k <= n_samples; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const PlantState x = plant.state();
    rt::AxisInput in;
    in.time_s = t;
    if (filter_pole > 0.0) x_filtered = filter_pole * x_filtered + (1.0 - filter_pole) * x[0];
    in.position_m = spec.position_sensor.measure(filter_pole > 0.0 ? x_filtered : x[0],
                                                 noisy_position ? position_noise.next() : 0.0);
    if (spec.pressure_sensor.enabled) {
      in.load_pressure_Pa =
          spec.pressure_sensor.measure(x[2], noisy_pressure ? pressure_noise.next() : 0.0, nominal.Ps);
    }
    rt::AxisOutput out;
    const rt::Status status = controller.step(in, out);
    ++result.stats.samples;
    if (rt::is_error(status)) ++result.stats.rejected_samples;
    if (spec.valve_drive.saturates(out.current_mA)) ++result.stats.saturated_samples;
    const double u_drive = spec.valve_drive.apply(out.current_mA);
    double u = u_drive;
    if (delay > 0) {
      u = pipe[head];
      pipe[head] = u_drive;
      head = head + 1 == delay ? 0 : head + 1;
    }

    const double i = plant.valve_current_mA(u);
    std::array<double, 4> z;
    z.fill(std::numeric_limits<double>::quiet_NaN());
    if (recording.true_normal_form) z = true_normal_form(plant, x, u, i, t, nominal);
    TraceRow r = trace_row(t, x, u, z, in, out);
    if (plant.two_chamber()) {
      const ChamberState c = plant.chamber_state();
      r.p_A = c[2];
      r.p_B = c[3];
      r.F_stop = plant.stop_force_N(i);
    }
    if (every > 0 && k % every == 0) result.trace.push_back(r);
    if (recording.sink != nullptr) recording.sink->sample(r);

    if (k == n_samples) break;
    if (!plant.advance(u, static_cast<double>(k + 1) * Ts)) {
      result.status = RunStatus::Diverged;
      result.message = plant.stop_reason();
      break;
    }
  }
  add_plant_stats(plant.stats(), result.stats);
  return result;
}

}  // namespace ehs::sim

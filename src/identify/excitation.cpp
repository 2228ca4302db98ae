// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/identify/excitation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <numbers>

#include "ehs/sim/sampled_loop.hpp"
#include "ehs/sim/sensors.hpp"

namespace ehs::identify {

std::string ExcitationSettings::validate(double ts, double stroke_m, std::string_view prefix) const {
  if (auto e = param::check(*this, prefix); !e.empty()) return e;
  const std::string p(prefix);
  if (!(f_end_Hz > f_start_Hz)) {
    return fmt::format("{}f_end_Hz: must be > {}f_start_Hz = {} (got {})", p, p, f_start_Hz, f_end_Hz);
  }
  if (!(f_end_Hz < 0.5 / ts)) {
    return fmt::format("{}f_end_Hz: must be < half the sample rate, {} Hz (got {})", p, 0.5 / ts, f_end_Hz);
  }
  if (!(std::abs(setpoint_m) < 0.5 * stroke_m)) {
    return fmt::format("{}setpoint_m: must be inside half the stroke, |x| < {} m (got {})", p, 0.5 * stroke_m,
                       setpoint_m);
  }
  if (signal == ExcitationSignal::Prbs) {
    if (!(prbs_clock_s >= ts * (1.0 - 1e-9))) {
      return fmt::format("{}prbs_clock_s: must be >= the sample time {} s (got {})", p, ts, prbs_clock_s);
    }
    if (prbs_seed >= (1 << prbs_register_bits)) {
      return fmt::format("{}prbs_seed: must be < 2^{}prbs_register_bits = {} (got {})", p, p, 1 << prbs_register_bits,
                         prbs_seed);
    }
  }
  if (signal == ExcitationSignal::VelocityRamps) {
    if (!(ramp_speed_min_m_per_s < ramp_speed_max_m_per_s)) {
      return fmt::format("{}ramp_speed_min_m_per_s: must be < {}ramp_speed_max_m_per_s = {} (got {})", p, p,
                         ramp_speed_max_m_per_s, ramp_speed_min_m_per_s);
    }
    if (!(std::abs(setpoint_m) + ramp_travel_m < 0.5 * stroke_m)) {
      return fmt::format("{}ramp_travel_m: |setpoint_m| + travel must be inside half the stroke, < {} m (got {})", p,
                         0.5 * stroke_m, std::abs(setpoint_m) + ramp_travel_m);
    }
  }
  return {};
}

namespace {
// Feedback masks of maximal-length Fibonacci registers, n = 2..24 (the stages of XAPP052's tap
// table, stage t at bit n - t; the register shifts right, the output is bit 0). A test checks
// that each period is 2^n - 1.
constexpr std::uint32_t kPrbsTaps[25] = {0,     0,     0x3,    0x3,    0x3,     0x5,  0x3,   0x3,  0x1D,
                                         0x11,  0x9,   0x5,    0x941,  0x1601,  0x2A01, 0x3,  0x100B, 0x9,
                                         0x81,  0x62001, 0x9,  0x5,    0x3,     0x21, 0x87};
}  // namespace

Prbs::Prbs(int n, std::uint32_t seed)
    : state_(seed), taps_(kPrbsTaps[std::clamp(n, 2, 24)]), mask_((1u << std::clamp(n, 2, 24)) - 1u),
      n_(std::clamp(n, 2, 24)) {
  state_ &= mask_;
  if (state_ == 0) state_ = 1;
}

bool Prbs::next() noexcept {
  const bool out = (state_ & 1u) != 0;
  const std::uint32_t fb = static_cast<std::uint32_t>(std::popcount(state_ & taps_) & 1);
  state_ = (state_ >> 1) | (fb << (n_ - 1));
  return out;
}

std::vector<RampPhase> ramp_schedule(const ExcitationSettings& e) {
  std::vector<RampPhase> out;
  const double X = e.ramp_travel_m, c = e.setpoint_m;
  double t = 0.0;
  auto move = [&](double from, double to, double v) {
    const double d = std::abs(to - from) / v;
    out.push_back({t, t + d, from, to > from ? v : -v});
    t += d;
  };
  auto hold = [&](double at) {
    if (e.ramp_hold_s <= 0.0) return;
    out.push_back({t, t + e.ramp_hold_s, at, 0.0});
    t += e.ramp_hold_s;
  };
  move(c, c - X, e.ramp_speed_max_m_per_s);
  hold(c - X);
  const int n = e.ramp_plateaus;
  for (int i = 0; i < n; ++i) {
    const double v = e.ramp_speed_min_m_per_s *
                     std::pow(e.ramp_speed_max_m_per_s / e.ramp_speed_min_m_per_s, static_cast<double>(i) / (n - 1));
    move(c - X, c + X, v);
    hold(c + X);
    move(c + X, c - X, v);
    hold(c - X);
  }
  return out;
}

ExcitationGenerator::ExcitationGenerator(const ExcitationSettings& e, double kff)
    : e_(e), kff_(kff), duration_(e.duration_s) {
  if (e.signal == ExcitationSignal::Prbs) {
    Prbs reg(e.prbs_register_bits, static_cast<std::uint32_t>(e.prbs_seed));
    const auto clocks = static_cast<std::size_t>(std::ceil(e.duration_s / e.prbs_clock_s)) + 2;
    prbs_.reserve(clocks);
    for (std::size_t k = 0; k < clocks; ++k) prbs_.push_back(reg.next() ? 1 : -1);
    return;
  }
  if (e.signal == ExcitationSignal::VelocityRamps) {
    ramps_ = ramp_schedule(e);
    duration_ = ramps_.empty() ? 0.0 : ramps_.back().t1_s;
    return;
  }
  if (e.signal != ExcitationSignal::Multisine) return;
  const int n = e.tones;
  double last = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double f =
        n == 1 ? e.f_start_Hz : e.f_start_Hz * std::pow(e.f_end_Hz / e.f_start_Hz, (i - 1.0) / (n - 1.0));
    const double h = std::max(1.0, std::round(f / e.f_start_Hz)) * e.f_start_Hz;  // a harmonic of f0
    if (h <= last) continue;
    last = h;
    f_Hz_.push_back(h);
  }
  const auto m = static_cast<double>(f_Hz_.size());
  for (std::size_t i = 0; i < f_Hz_.size(); ++i) {
    const double k = static_cast<double>(i + 1);
    phase_.push_back(-std::numbers::pi * k * (k - 1.0) / m);  // Schroeder
  }
  // The peak over one period 1/f0, sampled 20 times per period of the highest tone.
  const double T = 1.0 / e.f_start_Hz, dt = 1.0 / (20.0 * f_Hz_.back());
  double peak = 0.0;
  for (double t = 0.0; t < T; t += dt) peak = std::max(peak, std::abs(raw(t)));
  scale_ = peak > 0.0 ? 1.0 / (1.02 * peak) : 1.0;  // 2 %: the peak between the samples
}

double ExcitationGenerator::raw(double t) const noexcept {
  double s = 0.0;
  for (std::size_t i = 0; i < f_Hz_.size(); ++i)
    s += std::sin(2.0 * std::numbers::pi * f_Hz_[i] * t + phase_[i]);
  return s;
}

const RampPhase* ExcitationGenerator::phase_at(double t) const noexcept {
  if (ramps_.empty()) return nullptr;
  auto it = std::upper_bound(ramps_.begin(), ramps_.end(), t, [](double x, const RampPhase& p) { return x < p.t1_s; });
  return it == ramps_.end() ? &ramps_.back() : &*it;
}

double ExcitationGenerator::setpoint_m(double t) const noexcept {
  const RampPhase* p = phase_at(t);
  if (p == nullptr) return e_.setpoint_m;
  return p->x0_m + p->v_m_per_s * (std::min(t, p->t1_s) - p->t0_s);
}

double ExcitationGenerator::current_mA(double t) const noexcept {
  if (e_.signal == ExcitationSignal::VelocityRamps) {
    const RampPhase* p = phase_at(t);
    return p == nullptr || t >= p->t1_s ? 0.0 : kff_ * p->v_m_per_s;
  }
  const double fade = e_.fade_s > 0.0 ? std::min(1.0, t / e_.fade_s) : 1.0;
  if (e_.signal == ExcitationSignal::Prbs) {
    const auto k = std::min(prbs_.size() - 1, static_cast<std::size_t>(std::max(0.0, t) / e_.prbs_clock_s + 1e-9));
    return fade * e_.amplitude_mA * prbs_[k];
  }
  if (e_.signal == ExcitationSignal::Chirp) {
    const double r = e_.f_end_Hz / e_.f_start_Hz, T = e_.duration_s;
    const double phase =
        2.0 * std::numbers::pi * e_.f_start_Hz * T * (std::pow(r, t / T) - 1.0) / std::log(r);
    return fade * e_.amplitude_mA * std::sin(phase);
  }
  return fade * e_.amplitude_mA * scale_ * raw(t);
}

ExcitationController::ExcitationController(const ExcitationSettings& e, double ts, double rated,
                                           double stroke, double kff)
    : e_(e), gen_(e, kff), ts_(ts), rated_(rated), stroke_(stroke) {}

rt::Status ExcitationController::step(const rt::AxisInput& in, rt::AxisOutput& out) noexcept {
  const bool ramps = e_.signal == ExcitationSignal::VelocityRamps;
  out.reference_m = ramps ? gen_.setpoint_m(in.time_s) : e_.setpoint_m;
  if (!std::isfinite(in.position_m)) {
    out.current_mA = 0.0;
    out.status = rt::Status::NonFinitePosition;
    return out.status;
  }
  if (std::abs(in.position_m) > stroke_) {
    out.current_mA = 0.0;
    out.status = rt::Status::OutOfStroke;
    return out.status;
  }
  const double gain = ramps ? e_.ramp_position_gain_mA_per_m : e_.position_gain_mA_per_m;
  const double u = gain * (out.reference_m - in.position_m) + gen_.current_mA(in.time_s);
  out.current_mA = std::clamp(u, -rated_, rated_);
  out.status = out.current_mA != u ? rt::Status::Saturated : rt::Status::Ok;
  return out.status;
}

ExcitationRun run_excitation(const scenario::Scenario& s, const ExcitationSettings& e) {
  if (auto err = e.validate(s.axis.sample_time_s, s.axis.stroke_m); !err.empty())
    throw scenario::ScenarioError(err);
  if (e.log_chamber_pressures && s.true_plant.model != sim::PlantModel::TwoChamber) {
    throw scenario::ScenarioError(
        "excitation.log_chamber_pressures: needs true_plant.model = \"two_chamber\" (the load-pressure plant has "
        "no chamber pressures)");
  }
  sim::SampledLoopSpec spec = scenario::sampled_spec(s);
  const double kff = ramp_feedforward_mA_per_m_per_s(s);
  const double duration = ExcitationGenerator(e, kff).duration_s();
  spec.duration_s = duration;
  spec.max_trace_rows = std::max<std::int64_t>(
      spec.max_trace_rows, static_cast<std::int64_t>(duration / s.axis.sample_time_s) + 2);
  // At rest at the set point, holding the load (x3 = F_L / A_p of the true plant).
  spec.x0 = {e.setpoint_m, 0.0, sim::load_force_N(spec.load, 0.0) / spec.true_params.Ap_m2};
  ExcitationController c(e, s.axis.sample_time_s, s.axis.rated_current_mA, s.axis.stroke_m, kff);
  sim::Recording rec;
  rec.true_normal_form = true;
  const sim::RunResult r = sim::simulate_sampled(spec, c, rec);
  ExcitationRun out;
  out.completed = r.status == sim::RunStatus::Completed;
  out.message = r.message;
  sim::GaussianNoise noise(sim::stream_seed(static_cast<std::uint64_t>(s.sim.seed), 0x1d));
  sim::GaussianNoise chamber_noise(sim::stream_seed(static_cast<std::uint64_t>(s.sim.seed), 0x1e));
  for (const sim::TraceRow& row : r.trace) {
    out.log.t_s.push_back(row.t);
    out.log.current_mA.push_back(row.u);
    out.log.position_m.push_back(row.y);
    if (e.log_pressure) {
      out.log.load_pressure_Pa.push_back(s.sensors.pressure.measure(row.x3, noise.next(), s.plant.Ps_Pa));
    }
    if (e.log_chamber_pressures) {  // each transducer through sensors.pressure, its own noise stream
      out.log.pressure_A_Pa.push_back(s.sensors.pressure.measure(row.p_A, chamber_noise.next(), s.plant.Ps_Pa));
      out.log.pressure_B_Pa.push_back(s.sensors.pressure.measure(row.p_B, chamber_noise.next(), s.plant.Ps_Pa));
    }
    out.x1_true_m.push_back(row.x1);
    out.x3_true_Pa.push_back(row.x3);
  }
  return out;
}

double ramp_feedforward_mA_per_m_per_s(const scenario::Scenario& s) {
  const model::Coefficients c = model::derive_coefficients(s.plant);
  return c.h2 / (c.bu * std::sqrt(s.plant.Ps_Pa));
}

std::string excitation_profile_csv(const ExcitationSettings& e, double ts, double kff) {
  std::string out = "time_s,excitation_mA,setpoint_m\n";
  const ExcitationGenerator gen(e, kff);
  const auto n = static_cast<std::size_t>(std::floor(gen.duration_s() / ts + 1e-9));
  for (std::size_t k = 0; k <= n; ++k) {
    const double t = static_cast<double>(k) * ts;
    out += fmt::format("{:.10g},{:.10g},{:.10g}\n", t, gen.current_mA(t), gen.setpoint_m(t));
  }
  return out;
}

namespace {

// A C floating literal: shortest round trip, with a '.' where it would read as an integer.
std::string c_literal(double x) {
  std::string t = param::format_number(x);
  if (t.find_first_of(".e") == std::string::npos) t += ".0";
  return t;
}

}  // namespace

std::string excitation_profile_header(const ExcitationSettings& e, double ts, const std::string& origin,
                                      double kff) {
  const ExcitationGenerator gen(e, kff);
  const auto n = static_cast<std::size_t>(std::floor(gen.duration_s() / ts + 1e-9)) + 1;
  const bool ramps = e.signal == ExcitationSignal::VelocityRamps;
  std::string origin_c = origin;
  for (std::size_t at = origin_c.find("*/"); at != std::string::npos; at = origin_c.find("*/"))
    origin_c.replace(at, 2, "* /");
  std::string out = fmt::format(
      "/* Excitation profile written by `ehs excite` from {} (docs/identification.md).\n"
      " * Every sample k (t = k * EHS_EXCITATION_SAMPLE_TIME_S) the PLC applies\n"
      " *   u_k = EHS_EXCITATION_POSITION_GAIN_MA_PER_M * (EHS_EXCITATION_SETPOINT_M - y_k) + "
      "ehs_excitation_mA[k]\n"
      " * saturated at its rated current, and logs time_s, current_mA (u_k), position_m (y_k)\n"
      " * [, load_pressure_Pa] for `ehs identify`. */\n"
      "#ifndef EHS_EXCITATION_PROFILE_H\n#define EHS_EXCITATION_PROFILE_H\n\n"
      "#define EHS_EXCITATION_SAMPLE_TIME_S {}\n#define EHS_EXCITATION_SAMPLES {}u\n"
      "#define EHS_EXCITATION_POSITION_GAIN_MA_PER_M {}\n#define EHS_EXCITATION_SETPOINT_M {}\n\n"
      "static const float ehs_excitation_mA[EHS_EXCITATION_SAMPLES] = {{\n",
      origin_c, c_literal(ts), n, c_literal(ramps ? e.ramp_position_gain_mA_per_m : e.position_gain_mA_per_m),
      c_literal(e.setpoint_m));
  for (std::size_t k = 0; k < n; ++k) {
    out += fmt::format("{}{}f,{}", k % 8 == 0 ? "  " : " ",
                       c_literal(static_cast<float>(gen.current_mA(static_cast<double>(k) * ts))),
                       k % 8 == 7 || k + 1 == n ? "\n" : "");
  }
  out += "};\n";
  if (ramps) {
    out +=
        "\n/* velocity_ramps: the set point moves; use x_set,k = ehs_excitation_setpoint_m[k] in place of\n"
        " * EHS_EXCITATION_SETPOINT_M (the gain above is the ramp gain; ehs_excitation_mA is the velocity\n"
        " * feed-forward). */\n#define EHS_EXCITATION_SETPOINT_MOVES 1\n"
        "static const float ehs_excitation_setpoint_m[EHS_EXCITATION_SAMPLES] = {\n";
    for (std::size_t k = 0; k < n; ++k) {
      out += fmt::format("{}{}f,{}", k % 8 == 0 ? "  " : " ",
                         c_literal(static_cast<float>(gen.setpoint_m(static_cast<double>(k) * ts))),
                         k % 8 == 7 || k + 1 == n ? "\n" : "");
    }
    out += "};\n";
  }
  out += "\n#endif /* EHS_EXCITATION_PROFILE_H */\n";
  return out;
}

}  // namespace ehs::identify

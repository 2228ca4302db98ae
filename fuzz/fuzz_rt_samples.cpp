// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: arbitrary sample sequences for every controller of the real-time core, each made
// by scenario::make_controller from the shipped 1 kHz scenario with one controller.type. The bytes are
// decoded into samples whose time stamps advance, repeat, go back or jump, and whose position and
// pressure (and a streamed setpoint with or without derivatives) are normal, NaN, Inf, huge or
// denormal values or raw bit patterns. After every step every output field (the diagnostics too)
// must be finite, the current within the rated current, and the status one
// of rt::Status (named by rt::status_name); and no sequence may lock a controller out (below).
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "ehs/studies/runner.hpp"
#include "ehs/scenario/scenario.hpp"
#include "ehs/rt/axis_controller.hpp"
#include "ehs/scenario/controllers.hpp"
#include "fuzz_common.hpp"

namespace {

struct Axis {
  std::string type;
  std::unique_ptr<ehs::rt::AxisController> controller;
  double rated_mA = 0.0;
  bool needs_pressure = false;  ///< a missing (NaN) load pressure is a fault for it (the (72) forms with the sensor)
};

std::vector<Axis> make_axes() {
  const std::string text = ehs::fuzz::read_source_file("scenarios/paper/table2.toml");
  std::vector<Axis> axes;
  // Every controller of the registry (scenario::controllers()): a new row is fuzzed without an edit here.
  for (const auto& row : ehs::scenario::controllers()) {
    const std::string type(row.name);
    const ehs::scenario::Scenario s = ehs::scenario::parse_scenario(text, "table2.toml", {{"controller.type", type}});
    const bool needs_pressure =
        ehs::scenario::is_backstepping(type) && s.backstepping.pressure == ehs::rt::PressureSource::Sensor;
    axes.push_back({type, ehs::scenario::make_controller(s), s.axis.rated_current_mA, needs_pressure});
  }
  return axes;
}

class Bytes {
 public:
  Bytes(const std::uint8_t* d, std::size_t n) : d_(d), n_(n) {}
  [[nodiscard]] bool empty() const { return i_ >= n_; }
  std::uint8_t byte() { return i_ < n_ ? d_[i_++] : 0; }
  double raw_double() {
    std::uint64_t bits = 0;
    for (int k = 0; k < 8; ++k) bits = (bits << 8) | byte();
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  double unit() { return (byte() - 127.5) / 127.5; }  // in [-1, 1]

 private:
  const std::uint8_t* d_;
  std::size_t n_;
  std::size_t i_ = 0;
};

// One value by mode: 0..3 a plausible one (scale * unit), else a special or raw one.
double value(Bytes& b, std::uint8_t mode, double scale) {
  switch (mode % 10) {
    case 0:
    case 1:
    case 2:
    case 3: return scale * b.unit();
    case 4: return std::numeric_limits<double>::quiet_NaN();
    case 5: return (b.byte() & 1 ? 1.0 : -1.0) * std::numeric_limits<double>::infinity();
    case 6: return (b.byte() & 1 ? 1.0 : -1.0) * std::numeric_limits<double>::max();
    case 7: return (b.byte() & 1 ? 1.0 : -1.0) * std::numeric_limits<double>::denorm_min() * b.byte();
    case 8: return scale * 1e6 * b.unit();
    default: return b.raw_double();
  }
}

void check_output(const Axis& a, const ehs::rt::AxisOutput& out, ehs::rt::Status st, const ehs::rt::AxisInput& in,
                  std::size_t k) {
  const char* name = ehs::rt::status_name(st);
  EHS_FUZZ_CHECK(std::string(name) != "unknown", "%s: undefined status %d at sample %zu", a.type.c_str(),
                 static_cast<int>(st), k);
  EHS_FUZZ_CHECK(out.status == st, "%s: out.status %d differs from the returned %d", a.type.c_str(),
                 static_cast<int>(out.status), static_cast<int>(st));
  const double fields[] = {out.current_mA, out.reference_m, out.z_hat[0], out.z_hat[1], out.z_hat[2], out.z_hat[3],
                           out.k_d};
  const char* names[] = {"current_mA", "reference_m", "z_hat[0]", "z_hat[1]", "z_hat[2]", "z_hat[3]", "k_d"};
  for (int i = 0; i < 7; ++i) {
    EHS_FUZZ_CHECK(std::isfinite(fields[i]),
                   "%s: output %s = %g at sample %zu (status %s; input t = %g, y = %g, p = %g)", a.type.c_str(),
                   names[i], fields[i], k, name, in.time_s, in.position_m, in.load_pressure_Pa);
  }
  for (std::size_t i = 0; i < out.diagnostics.size(); ++i) {
    EHS_FUZZ_CHECK(std::isfinite(out.diagnostics[i]), "%s: output diagnostics[%zu] = %g at sample %zu (status %s)",
                   a.type.c_str(), i, out.diagnostics[i], k, name);
  }
  EHS_FUZZ_CHECK(std::abs(out.current_mA) <= a.rated_mA * (1.0 + 1e-12), "%s: |current| %g mA beyond %g mA",
                 a.type.c_str(), out.current_mA, a.rated_mA);
}

// Recovery: after any disturbance, a run of this many clean samples (time advancing by Ts +- 50 %
// from the previous one, a position inside the stroke, a finite or no pressure) must end with a
// command (status >= 0): no input sequence may lock the controller out.
constexpr std::size_t kRecoverWithin = 200;

// To explore beyond a known finding (both unset by default, as in CI):
// EHS_FUZZ_RT_MAX_ABS_TIME_S clips the time stamps to +- this; EHS_FUZZ_RT_SKIP_LOCKOUT=1 skips
// the recovery check.
double max_abs_time_s() {
  const char* v = std::getenv("EHS_FUZZ_RT_MAX_ABS_TIME_S");
  return v && *v ? std::strtod(v, nullptr) : std::numeric_limits<double>::infinity();
}
bool skip_lockout_check() {
  const char* v = std::getenv("EHS_FUZZ_RT_SKIP_LOCKOUT");
  return v && std::string(v) == "1";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static std::vector<Axis> axes = make_axes();
  static const double t_clip = max_abs_time_s();
  static const bool skip_lockout = skip_lockout_check();
  constexpr double kTs = 1e-3;
  for (Axis& a : axes) {
    a.controller->reset();
    Bytes b(data, size);
    double t = 0.0;  // the host's time line
    std::size_t clean = 0;
    for (std::size_t k = 0; !b.empty() && k < 4096; ++k) {
      const std::uint8_t m = b.byte();
      const double t_prev = t;
      ehs::rt::AxisInput in;
      bool glitch = false;
      switch (m >> 4) {  // time stamp
        case 6: t += kTs * (1.0 + 0.5 * b.unit()); break;               // jitter
        case 7: break;                                                  // repeated
        case 8: t -= kTs * (1 + b.byte()); break;                       // back in time
        case 9: t += kTs * std::ldexp(1.0, b.byte() % 64); break;       // a forward jump up to 2^63 Ts
        case 10: glitch = true; break;                                  // one wild stamp, time line kept
        case 11: t = value(b, b.byte(), 10.0); break;                   // the time line moves anywhere
        default: t += kTs; break;                                       // regular
      }
      if (!std::isfinite(t)) t = 0.0;
      in.time_s = glitch ? value(b, b.byte(), 1e9) : t;
      if (std::isfinite(in.time_s)) in.time_s = std::clamp(in.time_s, -t_clip, t_clip);
      in.position_m = value(b, m & 0x0f, 0.05);
      const std::uint8_t pm = b.byte();
      if (pm % 3 != 0) in.load_pressure_Pa = value(b, pm / 3, 1.2e7);
      // A streamed setpoint (position only, or with its derivatives) of any value, or none.
      const std::uint8_t sm = b.byte();
      if (sm % 4 != 0) in.setpoint_m = value(b, sm / 4, 0.05);
      if (sm % 4 == 2) {
        in.setpoint_velocity_m_s = value(b, b.byte(), 0.2);
        in.setpoint_acceleration_m_s2 = value(b, b.byte(), 2.0);
        in.setpoint_jerk_m_s3 = value(b, b.byte(), 50.0);
      }
      ehs::rt::AxisOutput out;
      const ehs::rt::Status st = a.controller->step(in, out);
      check_output(a, out, st, in, k);
      const double dt = in.time_s - t_prev;
      // A clean sample gives a finite pressure, or none (NaN) to a controller that does not need one.
      // A clean sample gives a physically possible pressure (|P_L| < P_s = 12 MPa), or none (NaN) to a
      // controller that does not need one.
      const bool pressure_ok = std::fabs(in.load_pressure_Pa) < 1.2e7 ||
                               (!a.needs_pressure && std::isnan(in.load_pressure_Pa) && pm % 3 == 0);
      const bool is_clean = !glitch && std::abs(dt - kTs) <= 0.5 * kTs && std::abs(in.position_m) < 0.04 &&
                            pressure_ok && std::abs(in.time_s) < 1e6;
      clean = is_clean ? clean + 1 : 0;
      EHS_FUZZ_CHECK(skip_lockout || clean < kRecoverWithin || !ehs::rt::is_error(st),
                     "%s: locked out: status %s after %zu clean samples (t = %.17g)", a.type.c_str(),
                     ehs::rt::status_name(st), clean, in.time_s);
    }
  }
  return 0;
}

#include "ehs/io/trace_columns.hpp"

#include <sstream>
#include <stdexcept>
#include <toml++/toml.h>

#include "ehs/sim/recorder.hpp"

namespace ehs::io {
namespace {

struct Estimates {
  TraceColumn z[4];
};

const TraceColumn kUnused{"", "1", "not estimated by this controller (always 0)"};

Estimates estimates_of(const Scenario& s) {
  const std::string& type = s.controller.type;
  if (type == "proposed") {
      return {{{"", "m", "HGESO estimate of z1 (position), (38)"},
               {"", "m/s", "HGESO estimate of z2 (velocity), (38)"},
               {"", "m/s^2", "HGESO estimate of z3 (acceleration), (38)"},
               {"", "m/s^3", "HGESO estimate of the lumped disturbance d, (38)"}}};
  }
  if (is_backstepping(type)) {
      return {{{"", "m", "measured position the law (72) uses"},
               {"", "m/s", "velocity the law (72) uses (backward difference of the position, optionally filtered)"},
               {"", "Pa", "load pressure P_L the law (72) uses (measured, or from the model)"},
               kUnused}};
  }
  if (type == "pid") return {{{"", "m", "measured position the PID uses"}, kUnused, kUnused, kUnused}};
  if (type == "ladrc") {
      // ESO state (y, y', .., y^(n-1), f) of order n: the i-th derivative is in m/s^i, f in m/s^n.
      const int n = ladrc_params(s).ladrc.order;
      const char* units[] = {"m", "m/s", "m/s^2", "m/s^3"};
      const char* names[] = {"position", "velocity", "acceleration", "jerk"};
      Estimates e{{kUnused, kUnused, kUnused, kUnused}};
      for (int i = 0; i <= n && i < 4; ++i) {
        if (i < n) {
          e.z[i] = {"", units[i], std::string("LADRC ESO estimate of the ") + names[i]};
        } else {
          e.z[i] = {"", units[i], "LADRC ESO estimate of the total disturbance f (y^(n) = f + b0 u)"};
        }
      }
      return e;
  }
  throw std::logic_error("trace_columns: unknown controller type");
}

}  // namespace

std::vector<TraceColumn> trace_columns(const Scenario& s) {
  const bool sampled = s.sim.mode == SimMode::Sampled;
  const Estimates e = estimates_of(s);
  std::vector<TraceColumn> c = {
      {"t", "s", sampled ? "time of the sample t_k = k Ts" : "time"},
      {"x1d", "m", "reference position x1d"},
      {"x1", "m", "true piston position x1"},
      {"x2", "m/s", "true piston velocity x2"},
      {"x3", "Pa", "true load pressure P_L = x3"},
      {"u", "mA", sampled ? "valve coil current applied on [t_k, t_k+1) (after DAC, saturation, delay)"
                          : "valve coil current u of the law (55)"},
      {"z1", "m", "true normal-form state z1 = x1, (7)"},
      {"z2", "m/s", "true normal-form state z2 = x2, (7)"},
      {"z3", "m/s^2", "true normal-form state z3 (acceleration), (7)-(8)"},
      {"z4", "m/s^3", "true lumped disturbance d = z4 (nominal alpha, beta), (9)"},
      {"z1_hat", e.z[0].unit, e.z[0].meaning},
      {"z2_hat", e.z[1].unit, e.z[1].meaning},
      {"z3_hat", e.z[2].unit, e.z[2].meaning},
      {"z4_hat", e.z[3].unit, e.z[3].meaning},
      {"k_d", s.controller.type == "proposed" ? "rad/s" : "1",
       s.controller.type == "proposed" ? "nonlinear gain k_d, (13)" : kUnused.meaning},
      {"y", "m", sampled ? "measured position the controller saw (ADC, noise)" : "measured position (= x1)"},
  };
  if (c.size() != sim::kTraceColumnCount) throw std::logic_error("trace_columns: out of step with the CSV");
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c[i].name != sim::kTraceColumns[i]) throw std::logic_error("trace_columns: out of step with the CSV");
  }
  return c;
}

std::string trace_columns_json(const Scenario& s) {
  toml::array cols;
  for (const auto& c : trace_columns(s)) {
    toml::table t;
    t.insert("name", c.name);
    t.insert("unit", c.unit);
    t.insert("meaning", c.meaning);
    cols.push_back(std::move(t));
  }
  toml::table root;
  root.insert("file", "trace.csv");
  root.insert("columns", std::move(cols));
  std::ostringstream os;
  os << toml::json_formatter{root};
  return os.str() + "\n";
}

}  // namespace ehs::io

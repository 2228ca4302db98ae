// SPDX-License-Identifier: BSD-3-Clause
#include "ehs/results/trace_columns.hpp"

#include <nlohmann/json.hpp>
#include <stdexcept>

#include "ehs/results/json_text.hpp"

#include "ehs/sim/recorder.hpp"

namespace ehs::results {
namespace {

struct Estimates {
  TraceColumn z[4];
  TraceColumn k_d;
};

const TraceColumn kUnused{"", "1", "not estimated by this controller (always 0)"};

// The z*_hat columns are the controller's first four diagnostics (AxisOutput::z_hat) and k_d its
// diagnostic "k_d": their names, units and meanings come from the controller itself (the proposed
// controller's in continuous time too, whose HGESO (38) gives the same estimates).
Estimates estimates_of(const scenario::Scenario& s) {
  const auto c = scenario::controller(s.controller.type).make(s);
  const auto d = c->diagnostics();
  Estimates e{{kUnused, kUnused, kUnused, kUnused}, kUnused};
  for (std::size_t i = 0; i < d.size(); ++i) {
    const TraceColumn col{"", std::string(d[i].unit),
                          std::string(d[i].meaning) + " (diagnostic " + std::string(d[i].name) + ")"};
    if (d[i].name == "k_d") {
      e.k_d = col;
    } else if (i < 4) {
      e.z[i] = col;
    }
  }
  return e;
}

}  // namespace

std::size_t trace_column_count(const scenario::Scenario& s) noexcept {
  return s.true_plant.model == sim::PlantModel::TwoChamber ? sim::kTraceColumnCount : sim::kBaseTraceColumnCount;
}

std::vector<TraceColumn> trace_columns(const scenario::Scenario& s) {
  const bool sampled = s.sim.mode == scenario::SimMode::Sampled;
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
      {"k_d", e.k_d.unit, e.k_d.meaning},
      {"y", "m", sampled ? "measured position the controller saw (ADC, noise)" : "measured position (= x1)"},
  };
  if (trace_column_count(s) == sim::kTraceColumnCount) {
    c[4].meaning = "true load pressure P_L = p_A - area_ratio p_B (two-chamber plant)";
    c.push_back({"p_A", "Pa", "true pressure of chamber A (gauge)"});
    c.push_back({"p_B", "Pa", "true pressure of chamber B (gauge)"});
    c.push_back({"F_stop", "N", "end-stop contact force on the piston (pushes into the stroke; 0 off the stops)"});
  }
  if (c.size() != trace_column_count(s)) throw std::logic_error("trace_columns: out of step with the CSV");
  for (std::size_t i = 0; i < c.size(); ++i) {
    if (c[i].name != sim::kTraceColumns[i]) throw std::logic_error("trace_columns: out of step with the CSV");
  }
  return c;
}

std::string trace_columns_json(const scenario::Scenario& s) {
  nlohmann::json cols = nlohmann::json::array();
  for (const auto& c : trace_columns(s)) cols.push_back({{"name", c.name}, {"unit", c.unit}, {"meaning", c.meaning}});
  return json_text(nlohmann::json{{"file", "trace.csv"}, {"columns", std::move(cols)}});
}

}  // namespace ehs::results

// SPDX-License-Identifier: BSD-3-Clause
// What a simulation run records: one row per output instant, plus how the run ended.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace ehs::sim {

/// One recorded instant. z1..z4 are the true normal-form states (7)-(9) of the simulated plant
/// (z4 = d, computed with the nominal alpha/beta); z*_hat are the observer's estimates.
struct TraceRow {
  double t = 0, x1d = 0, x1 = 0, x2 = 0, x3 = 0, u = 0;
  double z1 = 0, z2 = 0, z3 = 0, z4 = 0;
  double z1_hat = 0, z2_hat = 0, z3_hat = 0, z4_hat = 0;
  double k_d = 0;
  double y = 0;  ///< the measurement the controller saw (equals x1 in continuous time)
  // The two-chamber plant's own columns (true_plant.model = "two_chamber"; 0 otherwise).
  double p_A = 0, p_B = 0;  ///< chamber pressures [Pa]
  double F_stop = 0;        ///< end-stop contact force [N]
};

/// Column names, in the order of TraceRow's fields; one place for the CSV header and the writer.
/// The first kBaseTraceColumnCount are every run's; the rest only a two-chamber plant's.
inline constexpr const char* kTraceColumns[] = {"t", "x1d", "x1", "x2", "x3", "u", "z1", "z2", "z3", "z4",
                                                "z1_hat", "z2_hat", "z3_hat", "z4_hat", "k_d", "y",
                                                "p_A", "p_B", "F_stop"};
inline constexpr std::size_t kTraceColumnCount = sizeof(kTraceColumns) / sizeof(kTraceColumns[0]);
inline constexpr std::size_t kBaseTraceColumnCount = 16;
static_assert(sizeof(TraceRow) == kTraceColumnCount * sizeof(double));

[[nodiscard]] inline double trace_value(const TraceRow& r, std::size_t i) noexcept {
  const double* fields[] = {&r.t, &r.x1d, &r.x1, &r.x2, &r.x3, &r.u, &r.z1, &r.z2, &r.z3, &r.z4,
                            &r.z1_hat, &r.z2_hat, &r.z3_hat, &r.z4_hat, &r.k_d, &r.y,
                            &r.p_A, &r.p_B, &r.F_stop};
  return *fields[i];
}

/// Receives every sample of a run as it is produced (sampled loop: every controller step, whether
/// or not it is kept in the trace), e.g. a metrics accumulator, so that a run need not keep every
/// sample in memory to summarise it.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// Called once before the first sample: the time of the first sample and the time of the last
  /// one if the run completes (a run that stops early ends before it).
  virtual void begin(double t_first_s, double t_last_planned_s) = 0;
  virtual void sample(const TraceRow& row) = 0;
};

/// What a sampled run keeps: every trace_every-th sample (k = 0, trace_every, 2 trace_every, ..)
/// in RunResult::trace (0: none), and every sample fed to `sink` (if any).
struct Recording {
  std::size_t trace_every = 1;
  SampleSink* sink = nullptr;
  /// false: the rows given to `sink` carry NaN for the true normal form z1..z4 (no trace is then
  /// kept whatever trace_every says); it costs a friction slope per sample, which metrics do not need.
  bool true_normal_form = true;
};

enum class RunStatus { Completed, Diverged };

struct RunStats {
  std::size_t steps = 0;
  std::size_t rejected_steps = 0;
  std::size_t rhs_evaluations = 0;
  std::size_t samples = 0;            ///< sampled runs: controller steps taken
  std::size_t rejected_samples = 0;   ///< sampled runs: controller steps that returned Status < 0
  std::size_t saturated_samples = 0;  ///< sampled runs: commands clipped by the rated current
};

struct RunResult {
  RunStatus status = RunStatus::Completed;
  std::string message;  ///< why the run stopped early, naming time and state
  std::vector<TraceRow> trace;
  RunStats stats;
};

}  // namespace ehs::sim

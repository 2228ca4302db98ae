// SPDX-License-Identifier: BSD-3-Clause
// The budget of one simulation run: integrator steps and wall time. Every integration loop of
// the simulators counts its steps against one RunBudget; spending it stops the run (the CLI's
// exit 3) with a message that names the setting to change. No library type appears here.
#pragma once

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>

namespace ehs::sim {

/// A request to stop every run in progress, set by an embedding host (the Python module, on a
/// KeyboardInterrupt): RunBudget::exhausted() then returns true within 64 calls and message()
/// says the run was interrupted; the study loops (Monte Carlo, sweep, check) stop starting work.
/// The host clears it once the interrupted call has returned.
inline std::atomic<bool>& stop_requested() noexcept {
  static std::atomic<bool> flag{false};
  return flag;
}

/// The budget of one run: at most max_steps_per_s * duration_s + kMinStepBudget integrator steps
/// (accepted and rejected) and max_wall_time_s of wall time. A run that spends it stops (the
/// caller reports it as a stopped run, exit 3) with message() naming the setting to change.
class RunBudget {
 public:
  static constexpr double kMinStepBudget = 1000.0;  ///< covers the start-up of very short runs

  RunBudget(double max_steps_per_s, double max_wall_time_s, double duration_s) noexcept
      : max_steps_(max_steps_per_s * duration_s + kMinStepBudget),
        max_steps_per_s_(max_steps_per_s),
        max_wall_s_(max_wall_time_s),
        start_(std::chrono::steady_clock::now()) {}

  /// `steps` = steps taken so far (accepted + rejected). True once the budget is spent; the wall
  /// clock is read every 64 calls.
  [[nodiscard]] bool exhausted(std::size_t steps) noexcept {
    if (static_cast<double>(steps) > max_steps_) {
      why_ = Why::Steps;
      steps_ = steps;
      return true;
    }
    if ((++calls_ & 63u) == 0 && stop_requested().load(std::memory_order_relaxed)) {
      why_ = Why::Stopped;
      steps_ = steps;
      return true;
    }
    if ((calls_ & 63u) == 0 && std::isfinite(max_wall_s_)) {
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
      if (wall > max_wall_s_) {
        why_ = Why::Wall;
        steps_ = steps;
        return true;
      }
    }
    return false;
  }

  /// Why the budget was spent, naming the setting (call after exhausted() returned true).
  [[nodiscard]] std::string message() const {
    char buf[400];
    if (why_ == Why::Stopped) {
      std::snprintf(buf, sizeof buf, "interrupted after %zu integrator steps (a stop was requested)", steps_);
    } else if (why_ == Why::Wall) {
      std::snprintf(buf, sizeof buf,
                    "wall-time budget spent: more than sim.max_wall_time_s = %g s after %zu integrator steps "
                    "(raise sim.max_wall_time_s, or shorten sim.duration_s)",
                    max_wall_s_, steps_);
    } else {
      std::snprintf(buf, sizeof buf,
                    "integrator step budget spent: %zu steps, more than sim.max_steps_per_s = %g per simulated "
                    "second allows (the loop is too stiff or a setting is implausible; raise "
                    "sim.max_steps_per_s to allow more)",
                    steps_, max_steps_per_s_);
    }
    return buf;
  }

 private:
  enum class Why { None, Steps, Wall, Stopped };
  double max_steps_;
  double max_steps_per_s_;
  double max_wall_s_;
  std::chrono::steady_clock::time_point start_;
  unsigned calls_ = 0;
  std::size_t steps_ = 0;
  Why why_ = Why::None;
};

}  // namespace ehs::sim

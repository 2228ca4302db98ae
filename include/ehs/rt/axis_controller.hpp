// The interface of every sampled position controller in the real-time core (the proposed
// HGESO + nonlinear-gain backstepping, and the baselines), in the spirit of ruckig:
// construct from validated parameters (throws at setup), then `step(input, output)` returns a
// Status every sample and never throws, never allocates, never writes NaN to the output.
//
// Fault policy, shared by all controllers (implemented once, in SampleGuard):
//   - A sample whose position is NaN/Inf, or beyond the configured stroke, or whose time stamp
//     does not advance, is rejected with a named negative Status. The controller's state is not
//     updated from it (observers only predict). The current is held at the last good value for
//     the first rejected sample, then decays to zero as exp(-t_fault / fault_decay_s).
//   - The first good sample after a fault gives Status::Recovered and normal control resumes.
//     After more than `reinit_after_faults` consecutive rejected samples the observer is
//     re-initialised from the next good sample, as at start-up.
//   - Start-up: the first good sample initialises the observer at (y, 0, 0, 0) (NOTES item 6),
//     so there is no observer peaking.
#pragma once

#include <cstdint>
#include <limits>

namespace ehs::rt {

/// Non-negative: a command was computed from this sample. Negative: the sample was rejected.
enum class Status : std::int32_t {
  Ok = 0,
  Saturated = 1,          ///< command computed, then clipped to the rated current
  Recovered = 2,          ///< first good sample after one or more rejected ones
  NonFinitePosition = -1, ///< y is NaN or Inf
  OutOfStroke = -2,       ///< |y| beyond the stroke
  TimeNotAdvancing = -3,  ///< time stamp <= previous accepted time stamp (or non-finite)
  NonFinitePressure = -4, ///< a supplied load pressure is NaN/Inf (only where it is used)
  NonFiniteCommand = -5,  ///< the law produced NaN (internal error); the held current was applied
};

[[nodiscard]] constexpr bool is_error(Status s) noexcept { return static_cast<std::int32_t>(s) < 0; }
[[nodiscard]] const char* status_name(Status s) noexcept;

/// What the host gives the controller every sample.
struct AxisInput {
  double time_s = 0.0;       ///< sample time stamp; must strictly increase
  double position_m = 0.0;   ///< measured piston position y
  double load_pressure_Pa = std::numeric_limits<double>::quiet_NaN();  ///< optional; NaN = not measured
};

/// What the controller returns every sample. Always finite.
struct AxisOutput {
  double current_mA = 0.0;   ///< valve command, within +-rated current
  double reference_m = 0.0;  ///< x1d at this sample
  double z_hat[4] = {0, 0, 0, 0};  ///< estimates (z1, z2, z3, d) where the controller has them
  double k_d = 0.0;          ///< nonlinear gain used (0 where not applicable)
  Status status = Status::Ok;
};

/// Abstract sampled controller. Implementations are final classes with fixed-size state.
class AxisController {
 public:
  virtual ~AxisController() = default;
  virtual Status step(const AxisInput& in, AxisOutput& out) noexcept = 0;
  virtual void reset() noexcept = 0;
  [[nodiscard]] virtual double sample_time_s() const noexcept = 0;
};

}  // namespace ehs::rt

// SPDX-License-Identifier: BSD-3-Clause
// The installed real-time core through its C++ API (static library ehs::rt): the PID baseline and
// the proposed controller, a few samples each.
#include <cmath>
#include <cstdio>

#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/rt/pid.hpp"

int main() {
  ehs::rt::HgesoControllerParams p;
  ehs::rt::PidControllerParams q;
  if (!p.validate().empty() || !q.validate().empty()) return 1;
  ehs::rt::HgesoBacksteppingController c(p);
  ehs::rt::PidController pid(q);
  ehs::rt::AxisOutput a, b;
  for (int k = 0; k < 100; ++k) {
    const ehs::rt::AxisInput in{k * p.axis.sample_time_s, 1e-4 * k, std::nan("")};
    if (ehs::rt::is_error(c.step(in, a)) || ehs::rt::is_error(pid.step(in, b))) return 1;
    if (!std::isfinite(a.current_mA) || !std::isfinite(b.current_mA)) return 1;
  }
  std::printf("proposed u = %.6f mA, pid u = %.6f mA\nconsumer_rt_cpp ok\n", a.current_mA, b.current_mA);
  return 0;
}

// SPDX-License-Identifier: BSD-3-Clause
// Uses the installed real-time core: one HGESO controller, a few samples, prints the commands.
#include <cmath>
#include <cstdio>

#include "ehs/rt/hgeso_controller.hpp"
#include "ehs/version.hpp"

int main() {
  ehs::rt::HgesoControllerParams p;
  if (const std::string err = p.validate(); !err.empty()) {
    std::printf("invalid defaults: %s\n", err.c_str());
    return 1;
  }
  ehs::rt::HgesoBacksteppingController c(p);
  ehs::rt::AxisOutput out;
  for (int k = 0; k < 5; ++k) {
    const ehs::rt::Status s = c.step({k * p.axis.sample_time_s, 0.0, std::nan("")}, out);
    std::printf("k=%d status=%s u=%.4f mA\n", k, ehs::rt::status_name(s), out.current_mA);
    if (ehs::rt::is_error(s) || !std::isfinite(out.current_mA)) return 1;
  }
  std::printf("consumer ok\n");
  return 0;
}

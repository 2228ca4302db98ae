// SPDX-License-Identifier: BSD-3-Clause
// Fuzz target: the configuration library's two doors, ehs_config_create_from_toml and
// ehs_config_create_from_json, on arbitrary text (the first byte picks the door; the rest is the
// text, cut at its first NUL as a C string would be). A refused text must give a status and a
// message; an accepted one a controller whose steps (a short sequence of plausible samples, with
// and without a streamed setpoint) give a defined status and finite outputs. A crash, sanitizer
// report or failed check is a finding (scripts/fuzz.sh).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>

#include "ehs/config/ehs_config.h"
#include "ehs/rt/ehs_rt.h"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const bool json = (data[0] & 1) != 0;
  std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  text = text.c_str();  // a C string ends at its first NUL
  ehs_rt_controller* c = nullptr;
  char err[512];
  std::memset(err, 'x', sizeof err);
  const ehs_rt_status st = json ? ehs_config_create_from_json(text.c_str(), &c, err, sizeof err)
                                : ehs_config_create_from_toml(text.c_str(), &c, err, sizeof err);
  EHS_FUZZ_CHECK(std::memchr(err, '\0', sizeof err) != nullptr, "the message is not NUL-terminated");
  if (st != EHS_RT_OK) {
    EHS_FUZZ_CHECK(c == nullptr, "a refused configuration returned a controller (status %d)", static_cast<int>(st));
    EHS_FUZZ_CHECK(err[0] != '\0', "a refused configuration has no message (status %d)", static_cast<int>(st));
    return 0;
  }
  EHS_FUZZ_CHECK(c != nullptr, "status ok without a controller");
  ehs_rt_input in;
  ehs_rt_default_input(&in);
  ehs_rt_output out;
  for (int k = 0; k < 64; ++k) {
    in.time_s = 1e-3 * k;
    in.position_m = 1e-4 * std::sin(0.1 * k);
    in.load_pressure_Pa = 1e5 * std::cos(0.1 * k);
    in.setpoint_m = k >= 32 ? 0.01 : NAN;
    std::memset(&out, 0xff, sizeof out);
    out.struct_size = sizeof out;
    (void)ehs_rt_step(c, &in, &out);
    EHS_FUZZ_CHECK(std::isfinite(out.current_mA) && std::isfinite(out.reference_m) && std::isfinite(out.k_d),
                   "non-finite output at sample %d (u %g, r %g, kd %g)", k, out.current_mA, out.reference_m, out.k_d);
    for (double z : out.z_hat) EHS_FUZZ_CHECK(std::isfinite(z), "non-finite z_hat at sample %d", k);
    for (double d : out.diagnostics) EHS_FUZZ_CHECK(std::isfinite(d), "non-finite diagnostic at sample %d", k);
  }
  ehs_rt_destroy(c);
  return 0;
}

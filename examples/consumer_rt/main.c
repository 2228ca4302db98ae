/* SPDX-License-Identifier: BSD-3-Clause */
/* The installed real-time core through its C ABI (shared library libehs_rt.so): the ABI version,
 * the (72) 1 kHz variant, a few samples. */
#include <math.h>
#include <stdio.h>

#include "ehs/rt/ehs_rt.h"

int main(void) {
  ehs_rt_backstepping_params p;
  ehs_rt_controller* c = NULL;
  char err[256];
  int k;
  ehs_rt_output out;
  if ((ehs_rt_abi_version() >> 16) != (EHS_RT_ABI_VERSION >> 16)) return 1;
  ehs_rt_default_backstepping_params(&p, EHS_RT_BACKSTEPPING_1KHZ);
  p.pressure_source = 1; /* the HGESO estimate: no pressure sensor */
  if (ehs_rt_create_backstepping(&p, &c, err, sizeof err) != EHS_RT_OK) {
    printf("create: %s\n", err);
    return 1;
  }
  out.struct_size = sizeof out;
  for (k = 0; k < 100; ++k) {
    ehs_rt_input in;
    ehs_rt_default_input(&in);
    in.time_s = k * p.sample_time_s;
    in.position_m = 1e-4 * k;
    if (ehs_rt_step(c, &in, &out) < 0 || !isfinite(out.current_mA)) return 1;
  }
  ehs_rt_destroy(c);
  printf("u = %.6f mA\nconsumer_rt_c ok\n", out.current_mA);
  return 0;
}

/* SPDX-License-Identifier: BSD-3-Clause */
/* A PLC-side program that configures its axis from a scenario file through the configuration
 * library (libehs_config.so, ehs/config/ehs_config.h):
 *   cc -std=c99 main.c $(pkg-config --cflags --libs ehs-config) -lm -o axis && ./axis scenario.toml
 * Creates the controller from the file's text, steps it 100 samples, then shows the message of a
 * refused setting. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "ehs/config/ehs_config.h"

int main(int argc, char** argv) {
  FILE* f;
  long n;
  char* text;
  char err[512];
  ehs_rt_controller* c = NULL;
  ehs_rt_output out;
  int k;
  if (argc != 2 || (f = fopen(argv[1], "rb")) == NULL) {
    fprintf(stderr, "usage: %s SCENARIO.toml\n", argv[0]);
    return 2;
  }
  fseek(f, 0, SEEK_END);
  n = ftell(f);
  fseek(f, 0, SEEK_SET);
  text = (char*)malloc((size_t)n + 1);
  if (text == NULL || fread(text, 1, (size_t)n, f) != (size_t)n) return 1;
  text[n] = '\0';
  fclose(f);
  if (ehs_config_create_from_toml(text, &c, err, sizeof err) != EHS_RT_OK) {
    printf("%s: %s\n", argv[1], err);
    free(text);
    return 2;
  }
  free(text);
  out.struct_size = sizeof out;
  for (k = 0; k < 100; ++k) {
    ehs_rt_input in;
    ehs_rt_default_input(&in);
    in.time_s = k * 1e-3;
    in.position_m = 1e-4 * k;
    if (ehs_rt_step(c, &in, &out) < 0 || !isfinite(out.current_mA)) return 1;
  }
  ehs_rt_destroy(c);
  printf("u = %.6f mA\n", out.current_mA);
  /* A refused setting: the message names the key, the rule and the value. */
  if (ehs_config_create_from_json("{\"plant\": {\"m\": -1}}", &c, err, sizeof err) != EHS_RT_INVALID_PARAMS ||
      c != NULL) {
    return 1;
  }
  printf("refused: %s\nconsumer_config ok\n", err);
  return 0;
}

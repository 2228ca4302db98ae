/* SPDX-License-Identifier: BSD-3-Clause */
/* A plain-C host of the real-time core: creates the HGESO controller through the C ABI, closes the
 * loop on a crude plant stand-in (the nominal model (1)-(6) without friction or load, midpoint
 * rule at 10 us) for 1000 samples at 1 kHz, feeds one NaN sample and one time stamp of 1e9, a NULL
 * input and absurd settings, and prints what happened.
 * Exits non-zero on any unexpected status or a non-finite / out-of-range command. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "ehs/rt/ehs_rt.h"

typedef struct {
  double x1, x2, pl; /* position [m], velocity [m/s], load pressure [Pa] */
} plant_state;

static void plant_rhs(const ehs_rt_params* p, const plant_state* s, double u, plant_state* d) {
  const double ctl = p->Cil_m5_per_Ns + 0.5 * p->Cel_m5_per_Ns;
  const double drop = p->Ps_Pa - (u > 0 ? 1.0 : (u < 0 ? -1.0 : 0.0)) * s->pl;
  const double q = p->Cd * p->w_m * p->kv_m_per_mA * u * sqrt((drop > 0 ? drop : 0) / p->rho_kg_per_m3);
  d->x1 = s->x2;
  d->x2 = (-p->k_N_per_m * s->x1 - p->b_Ns_per_m * s->x2 + p->Ap_m2 * s->pl) / p->m_kg;
  d->pl = 4.0 * p->beta_e_Pa / p->Vt_m3 * (q - p->Ap_m2 * s->x2 - ctl * s->pl);
}

static void plant_advance(const ehs_rt_params* p, plant_state* s, double u, double dt) {
  const int n = 100;
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    plant_state k1, mid, k2;
    plant_rhs(p, s, u, &k1);
    mid.x1 = s->x1 + 0.5 * h * k1.x1;
    mid.x2 = s->x2 + 0.5 * h * k1.x2;
    mid.pl = s->pl + 0.5 * h * k1.pl;
    plant_rhs(p, &mid, u, &k2);
    s->x1 += h * k2.x1;
    s->x2 += h * k2.x2;
    s->pl += h * k2.pl;
  }
}

/* The version-1.0 layouts, as a client compiled against the previous header declared them: the
 * version-1.0 field list of ehs_rt_params.h, without the fields appended in version 1.1. */
typedef struct {
  size_t struct_size;
  EHS_RT_PARAMS_FIELDS_V1_0(EHS_RT_DECLARE_PARAM)
} params_v1_0;
typedef struct {
  size_t struct_size;
  double time_s, position_m, load_pressure_Pa;
} input_v1_0;

/* An old client runs with the defaults of the new fields: its controller steps exactly as one
 * created from the current defaults. Returns the number of failures. */
static int old_layout_client(void) {
  ehs_rt_params now;
  params_v1_0 old;
  ehs_rt_controller *a = NULL, *b = NULL;
  char err[256];
  int k, failures = 0;
  ehs_rt_default_params(&now);
  memcpy(&old, &now, sizeof old); /* the old client's defaults were the same for its fields */
  old.struct_size = sizeof old;
  if ((ehs_rt_abi_version() >> 16) != (EHS_RT_ABI_VERSION >> 16)) return 1;
  if (sizeof old >= sizeof now || ehs_rt_create((const ehs_rt_params*)(const void*)&old, &a, err, sizeof err) != EHS_RT_OK ||
      ehs_rt_create(&now, &b, err, sizeof err) != EHS_RT_OK) {
    fprintf(stderr, "old-layout client: create failed: %s\n", err);
    return 1;
  }
  for (k = 0; k < 100; ++k) {
    input_v1_0 in_old;
    ehs_rt_input in_now;
    ehs_rt_output oa, ob;
    in_old.struct_size = sizeof in_old;
    in_old.time_s = k * 1e-3;
    in_old.position_m = 1e-5 * k;
    in_old.load_pressure_Pa = NAN;
    ehs_rt_default_input(&in_now);
    in_now.time_s = in_old.time_s;
    in_now.position_m = in_old.position_m;
    oa.struct_size = ob.struct_size = sizeof oa;
    if (ehs_rt_step(a, (const ehs_rt_input*)(const void*)&in_old, &oa) != ehs_rt_step(b, &in_now, &ob) ||
        oa.current_mA != ob.current_mA) {
      ++failures;
    }
  }
  printf("old-layout client (params %u bytes, input %u bytes; now %u, %u): %s\n", (unsigned)sizeof old,
         (unsigned)sizeof(input_v1_0), (unsigned)sizeof now, (unsigned)sizeof(ehs_rt_input),
         failures ? "DIFFERS" : "same commands with the defaults of the new fields");
  ehs_rt_destroy(a);
  ehs_rt_destroy(b);
  return failures;
}

int main(void) {
  ehs_rt_params p;
  char err[256];
  ehs_rt_controller* c = NULL;
  int failures = 0;

  /* Invalid parameters are refused with a message. */
  ehs_rt_default_params(&p);
  p.sample_time_s = -1.0;
  if (ehs_rt_create(&p, &c, err, sizeof err) != EHS_RT_INVALID_PARAMS || c != NULL ||
      strstr(err, "sample_time_s") == NULL) {
    fprintf(stderr, "expected invalid_params for a negative sample time, got '%s'\n", err);
    ++failures;
  } else {
    printf("rejected as expected: %s\n", err);
  }

  /* Individually valid but absurd settings are refused too, naming the field. */
  {
    int i;
    for (i = 0; i < 3; ++i) {
      const char* field = i == 0 ? "axis.sample_time_s" : (i == 1 ? "plant.m" : "plant.beta_e");
      ehs_rt_default_params(&p);
      if (i == 0) p.sample_time_s = 1e-300;
      if (i == 1) p.m_kg = 1e-300;
      if (i == 2) p.beta_e_Pa = 1e308;
      if (ehs_rt_create(&p, &c, err, sizeof err) != EHS_RT_INVALID_PARAMS || c != NULL || strstr(err, field) == NULL) {
        fprintf(stderr, "expected invalid_params naming %s, got '%s'\n", field, err);
        ++failures;
      } else {
        printf("rejected as expected: %s\n", err);
      }
    }
  }

  ehs_rt_default_params(&p);
  if (ehs_rt_create(&p, &c, err, sizeof err) != EHS_RT_OK) {
    fprintf(stderr, "create failed: %s\n", err);
    return 1;
  }

  plant_state x = {0.0, 0.0, 0.0};
  double peak = 0.0, max_u = 0.0;
  const int n = 1000, nan_at = 600, jump_at = 700;
  for (int k = 0; k < n; ++k) {
    ehs_rt_input in;
    ehs_rt_output out;
    ehs_rt_default_input(&in);
    out.struct_size = sizeof out;
    in.time_s = k == jump_at ? 1e9 : k * p.sample_time_s; /* one glitch of the host's clock */
    in.position_m = k == nan_at ? NAN : x.x1;
    in.load_pressure_Pa = NAN;
    const ehs_rt_status s = ehs_rt_step(c, &in, &out);
    const ehs_rt_status expected =
        k == nan_at ? EHS_RT_NON_FINITE_POSITION
                    : (k == jump_at ? EHS_RT_TIME_JUMP
                                    : (k == nan_at + 1 || k == jump_at + 1 ? EHS_RT_RECOVERED : EHS_RT_OK));
    if (s != expected && !(expected == EHS_RT_OK && s == EHS_RT_SATURATED)) {
      fprintf(stderr, "sample %d: status %s, expected %s\n", k, ehs_rt_status_name(s), ehs_rt_status_name(expected));
      ++failures;
    }
    if (!isfinite(out.current_mA) || fabs(out.current_mA) > p.rated_current_mA || !isfinite(out.reference_m)) {
      fprintf(stderr, "sample %d: bad current %g\n", k, out.current_mA);
      ++failures;
    }
    if (k == nan_at) printf("NaN sample %d: %s, held current %.3f mA\n", k, ehs_rt_status_name(s), out.current_mA);
    if (k == nan_at + 1) printf("next sample: %s\n", ehs_rt_status_name(s));
    if (k == jump_at) printf("time stamp 1e9 at sample %d: %s\n", k, ehs_rt_status_name(s));
    if (k == jump_at + 1) printf("next sample: %s (not locked out)\n", ehs_rt_status_name(s));
    if (k >= n / 2) {
      const double e = fabs(x.x1 - out.reference_m);
      if (e > peak) peak = e;
    }
    if (fabs(out.current_mA) > max_u) max_u = fabs(out.current_mA);
    plant_advance(&p, &x, out.current_mA, p.sample_time_s);
  }
  printf("tracked 0.02 sin(pi t) for %d samples: peak error over the second half %.2f um, max |u| %.2f mA\n", n,
         peak * 1e6, max_u);
  if (!(peak < 50e-6)) {
    fprintf(stderr, "tracking error too large\n");
    ++failures;
  }
  /* A NULL input still writes the output. */
  {
    ehs_rt_output out;
    out.struct_size = sizeof out;
    out.status = EHS_RT_OK;
    out.current_mA = 123.0;
    if (ehs_rt_step(c, NULL, &out) != EHS_RT_NULL_ARGUMENT || out.status != EHS_RT_NULL_ARGUMENT ||
        out.current_mA != 0.0) {
      fprintf(stderr, "NULL input: output not written (status %d, current %g)\n", (int)out.status, out.current_mA);
      ++failures;
    } else {
      printf("NULL input: %s, %g mA\n", ehs_rt_status_name(out.status), out.current_mA);
    }
  }
  ehs_rt_reset(c);
  ehs_rt_destroy(c);
  ehs_rt_destroy(NULL);
  failures += old_layout_client();
  printf("ABI version 0x%08x\n", (unsigned)ehs_rt_abi_version());
  printf("%s\n", failures ? "FAILED" : "ok");
  return failures ? 1 : 0;
}

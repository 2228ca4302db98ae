/* SPDX-License-Identifier: BSD-3-Clause */
/* C ABI of the real-time core for PLC and embedded hosts: every sampled controller of ehs::rt
 * (the proposed HGESO + nonlinear-gain backstepping, the conventional backstepping (72) and its
 * 1 kHz variants, PID, LADRC, P + velocity feedforward) behind one opaque handle. Plain C99.
 *
 *   ehs_rt_params p;
 *   ehs_rt_default_params(&p);            // the paper's settings, Ts = 1 ms; sets p.struct_size
 *   p.reference_frequency_Hz = 2.0;
 *   char err[256];
 *   ehs_rt_controller* c = NULL;
 *   if (ehs_rt_create(&p, &c, err, sizeof err) != EHS_RT_OK) { puts(err); return 1; }
 *   for (;;) {                            // every Ts, in the real-time task
 *     ehs_rt_input in;
 *     ehs_rt_default_input(&in);          // sets struct_size; no setpoint streamed, enabled
 *     in.time_s = t; in.position_m = y;   // time stamp [s], position [m]
 *     ehs_rt_output out;
 *     out.struct_size = sizeof out;
 *     ehs_rt_status s = ehs_rt_step(c, &in, &out);   // never blocks, allocates or fails hard
 *     write_valve_current(out.current_mA);           // always finite, within +-rated current
 *   }
 *   ehs_rt_destroy(c);
 *
 * VERSIONING RULES (ABI version EHS_RT_ABI_VERSION, queried at run time by ehs_rt_abi_version()):
 *   1. Every struct passed across the ABI begins with `size_t struct_size`, which the client sets
 *      to sizeof the struct as it was compiled (the ehs_rt_default_* functions do it).
 *   2. Fields are only ever appended at the end of a struct; none is removed, reordered or
 *      changes type or meaning within a major ABI version.
 *   3. The library reads (params, input) and writes (output) only the fields that lie entirely
 *      within struct_size. A field a client does not know takes its default: the default of the
 *      C++ parameter struct for params, "not given" for input, not written for output. So a client
 *      compiled against an older header keeps working with a newer library.
 *   4. A struct_size smaller than the struct's first version (EHS_RT_*_MIN_SIZE) is refused with
 *      EHS_RT_BAD_STRUCT_SIZE (create) or written as that status (step).
 *   5. ehs_rt_abi_version() >> 16 is the major version: a client must refuse a library whose major
 *      version differs from the header's EHS_RT_ABI_VERSION >> 16.
 * History: 0x00010000 the first versioned ABI; 0x00010001 appended reference_shaper_bandwidth_rad_s
 * to every params struct; 0x00010002 appended dhat_max_m_s3 to ehs_rt_params; 0x00010003 appended
 * reference_smooth_start_s to every params struct and added the run-time parameter functions
 * (ehs_rt_update_*_params, ehs_rt_params_pending, EHS_RT_PARAMS_PENDING) (the fields after the
 * markers "version 1.x" in ehs_rt_params.h); 0x00010004 added ehs_rt_library_version(); 0x00010005
 * appended input_gain_factor to ehs_rt_params (the controller's model of the valve gain is
 * input_gain_factor x kv_m_per_mA; before, `ehs export` folded it into kv_m_per_mA); 0x00010006
 * appended area_ratio to every params struct (the single-rod load-pressure model, docs/fidelity.md;
 * 1 = the double rod of the paper, as before); 0x00010007 changed the default of
 * reference_shaper_bandwidth_rad_s (every params struct) from 100 to inf: a streamed position
 * setpoint's derivatives come from the cubic fit over the last 8 samples (no lag on a smooth
 * stream) unless a finite bandwidth selects the shaper w^4/(s+w)^4 (set 100 for the behaviour of
 * 1.1-1.6; a client that relies on the shaper checks ehs_rt_abi_version() >= 0x00010007 or sets
 * the field; docs/realtime-core.md); 0x00010008 added the P + velocity feedforward controller
 * (ehs_rt_p_vff_params, ehs_rt_default_p_vff_params, ehs_rt_create_p_vff,
 * ehs_rt_update_p_vff_params).
 *
 * TWO VERSIONS: the ABI version above (major.minor, 1.8) is the contract of this header; the
 * library version (ehs_rt_library_version(), e.g. "0.1.0") is the version of ehs itself,
 * project(VERSION) in CMakeLists.txt, which ehs --version, ehs.__version__ and the .pc files also
 * report. The SONAME libehs_rt.so.N carries the library's major version N. The two move together
 * only on a break: a change that breaks rules 1-5 raises the ABI major version and the library's
 * major version, and with it the SONAME; appending a field or a function raises only the ABI's
 * minor version. While ehs is 0.x the SONAME is .so.0 and the ABI major version 1
 * (docs/packaging.md, "SONAME and ABI policy").
 *
 * Status codes mirror ehs::rt::Status (>= 0: a command was computed; < 0: the sample was rejected
 * and the safe current of the fault policy was output), plus setup errors below -99.
 * Link: `cc app.c $(pkg-config --cflags --libs ehs-rt) -lm` (the shared libehs_rt.so, found at run
 * time through the RUNPATH the .pc file gives), or in CMake `find_package(ehs COMPONENTS rt)` and
 * ehs::rt_shared / ehs::rt (static; it brings the C++ runtime a C program needs). By hand, static:
 * libehs_rt.a libehs_model.a -lstdc++ -lm. docs/packaging.md.
 *
 * Params structs and the input struct: generated (ehs_rt_params.h) by tools/gen_c_abi.cpp from the
 * descriptions of the C++ structs (describe(), beside each struct: the parameter structs and
 * ehs::rt::AxisInput), which also give the library's mapping table: no hand-mirrored field list.
 * A new described field is appended at the end of its struct.
 */
#ifndef EHS_RT_H
#define EHS_RT_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define EHS_RT_ABI_VERSION 0x00010008u

typedef enum ehs_rt_status {
  EHS_RT_OK = 0,
  EHS_RT_SATURATED = 1,             /* command clipped to the rated current */
  EHS_RT_RECOVERED = 2,             /* first good sample after rejected ones */
  EHS_RT_LATE_SAMPLE = 3,           /* accepted; interval > 1.5 periods (missed cycles) */
  EHS_RT_EARLY_SAMPLE = 4,          /* accepted; interval < 0.5 periods */
  EHS_RT_DISABLED = 5,              /* the axis is disabled: output 0, the observer keeps tracking */
  EHS_RT_NON_FINITE_POSITION = -1,  /* position NaN or Inf */
  EHS_RT_OUT_OF_STROKE = -2,        /* |position| > stroke */
  EHS_RT_TIME_NOT_ADVANCING = -3,   /* time stamp <= last accepted one, or not finite */
  EHS_RT_NON_FINITE_PRESSURE = -4,  /* the pressure a (72) controller with sensor needs is NaN/Inf */
  EHS_RT_NON_FINITE_COMMAND = -5,   /* internal: the law gave NaN, the held current was output */
  EHS_RT_TIME_JUMP = -6,            /* time stamp > 10.5 periods after the last accepted one (rejected) */
  EHS_RT_INVALID_PARAMS = -100,     /* create: parameters rejected, see the message */
  EHS_RT_NULL_ARGUMENT = -101,      /* a required pointer was NULL */
  EHS_RT_OUT_OF_MEMORY = -102,      /* create: allocation failed */
  EHS_RT_BAD_STRUCT_SIZE = -103,    /* struct_size smaller than the struct's first version */
  EHS_RT_PARAMS_PENDING = -104      /* update: a change published earlier waits for a step (since 1.3) */
} ehs_rt_status;
/* EHS_RT_PARAMS_PENDING was a macro (a cast of -104) before it joined the enum, with the same
 * value and type: defined to itself so that `#ifdef EHS_RT_PARAMS_PENDING` keeps working. */
#define EHS_RT_PARAMS_PENDING EHS_RT_PARAMS_PENDING

typedef enum ehs_rt_reference_kind {
  EHS_RT_REFERENCE_SINE = 0,          /* offset + amplitude sin(2 pi f t + phase) */
  EHS_RT_REFERENCE_SMOOTHED_STEP = 1  /* offset -> offset + amplitude at step_time, 4th-order filter */
} ehs_rt_reference_kind;

typedef enum ehs_rt_backstepping_variant {
  EHS_RT_BACKSTEPPING_PRINTED = 0, /* (72) with the printed gains */
  EHS_RT_BACKSTEPPING_1KHZ = 1,    /* k2b = 1500, velocity filter 300 rad/s (docs/baselines.md) */
  EHS_RT_BACKSTEPPING_TUNED = 2    /* the 1 kHz variant with k0b = 1e5 */
} ehs_rt_backstepping_variant;

typedef struct ehs_rt_controller ehs_rt_controller; /* opaque */

/* The params structs (ehs_rt_params, ehs_rt_backstepping_params, ehs_rt_pid_params,
 * ehs_rt_ladrc_params, ehs_rt_p_vff_params) with their first versions' sizes
 * EHS_RT_*_PARAMS_MIN_SIZE, one sample's input ehs_rt_input (ehs::rt::AxisInput), and each
 * controller's ehs_rt_default_*_params, ehs_rt_create* and ehs_rt_update_*_params: generated from
 * the registry's rows and the descriptions of the C++ structs, each field with its unit, rule and
 * default. */
#include "ehs_rt_params.h"
#if EHS_RT_PARAMS_LAYOUT_VERSION > EHS_RT_ABI_VERSION
#error "a params or input field was appended (ehs_rt_params.h): raise EHS_RT_ABI_VERSION to EHS_RT_PARAMS_LAYOUT_VERSION"
#endif

/* One sample's output (ehs::rt::AxisOutput), always finite. z_hat: the first four diagnostics
 * (for the proposed controller the observer estimates z1..z4); diagnostics: the controller's
 * named diagnostics (ehs_rt_diagnostic_name). */
#define EHS_RT_MAX_DIAGNOSTICS 6
typedef struct ehs_rt_output {
  size_t struct_size;
  double current_mA;  /* valve command, finite, within +-rated_current_mA */
  double reference_m; /* the setpoint x1d at this sample */
  double z_hat[4];
  double k_d;         /* nonlinear gain used (proposed controller) */
  ehs_rt_status status;
  double diagnostics[EHS_RT_MAX_DIAGNOSTICS];
} ehs_rt_output;

/* The first versions' sizes (rule 4); the params structs' are in ehs_rt_params.h. */
#define EHS_RT_INPUT_MIN_SIZE (offsetof(ehs_rt_input, load_pressure_Pa) + sizeof(double))
#define EHS_RT_OUTPUT_MIN_SIZE (offsetof(ehs_rt_output, status) + sizeof(ehs_rt_status))

/* The library's ABI version (compare its major part with EHS_RT_ABI_VERSION >> 16). */
uint32_t ehs_rt_abi_version(void);
/* The library's version, "MAJOR.MINOR.PATCH" (ehs's own version, 0.x.y; since ABI 1.4): static
 * storage, never NULL. Its major part is the N of the SONAME libehs_rt.so.N. */
const char* ehs_rt_library_version(void);

/* ehs_rt_default_*_params (ehs_rt_params.h): fill with the defaults of the C++ parameter struct
 * and set struct_size = sizeof *p. The baseline (72)'s takes the variant: */
void ehs_rt_default_backstepping_params(ehs_rt_backstepping_params* p, ehs_rt_backstepping_variant variant);
/* time 0, position 0, nothing else given, enabled; struct_size = sizeof *in. */
void ehs_rt_default_input(ehs_rt_input* in);

/* Create: ehs_rt_create, ehs_rt_create_backstepping, _pid, _ladrc, _p_vff (ehs_rt_params.h)
 * validate p and create a controller. On EHS_RT_INVALID_PARAMS / EHS_RT_BAD_STRUCT_SIZE the message
 * naming the field and the rule is written to err (NUL-terminated, truncated to err_size; err may
 * be NULL) and *out is set to NULL. */

/* One sample. Never allocates; returns the status also written to out->status. If c or in is NULL,
 * or in->struct_size is too small, and out is valid, out is still written: current 0 mA, every
 * field 0, status EHS_RT_NULL_ARGUMENT / EHS_RT_BAD_STRUCT_SIZE. */
ehs_rt_status ehs_rt_step(ehs_rt_controller* c, const ehs_rt_input* in, ehs_rt_output* out);

/* Back to the state before the first sample. */
void ehs_rt_reset(ehs_rt_controller* c);

/* Frees the controller (NULL is allowed). */
void ehs_rt_destroy(ehs_rt_controller* c);

/* "ok", "saturated", ..., "invalid_params"; never NULL. */
const char* ehs_rt_status_name(ehs_rt_status s);

/* The number of diagnostics of c, and the name / unit of diagnostic i ("" when out of range). */
int ehs_rt_diagnostic_count(const ehs_rt_controller* c);
const char* ehs_rt_diagnostic_name(const ehs_rt_controller* c, int i);
const char* ehs_rt_diagnostic_unit(const ehs_rt_controller* c, int i);

/* ---- Parameters at run time (docs/realtime-core.md, "Parameters at run time") ----------------
 * ehs_rt_update_params, ehs_rt_update_backstepping_params, _pid_, _ladrc_, _p_vff_params
 * (ehs_rt_params.h): validate a new parameter set for a running controller and publish it; it takes
 * effect at the start of the next ehs_rt_step() (the sample boundary), keeping every state
 * (observer estimates, integrators, setpoint shaper, fault counters), with no allocation in the
 * step. Call it from a NON-real-time thread (it validates, discretises and may allocate); one
 * such thread may call it while the real-time thread calls ehs_rt_step() (a lock-free
 * single-producer/single-consumer handoff). The struct follows the versioning rules of create:
 * fields beyond struct_size take the C++ defaults, as in ehs_rt_create*.
 * Returns EHS_RT_OK (published), EHS_RT_INVALID_PARAMS (refused: err names the field, the rule
 * and the value; the running parameters are kept; also for a struct of another controller type,
 * and for what cannot change at run time: sample_time_s, the LADRC order, the (72) pressure
 * source), EHS_RT_PARAMS_PENDING (a change published earlier has not been taken by a step yet:
 * nothing changed, call again after the next sample), EHS_RT_NULL_ARGUMENT, EHS_RT_BAD_STRUCT_SIZE.
 */
/* 1 while a published change waits for the next step, else 0 (also for NULL). */
int ehs_rt_params_pending(const ehs_rt_controller* c);

#ifdef __cplusplus
}
#endif

#endif /* EHS_RT_H */

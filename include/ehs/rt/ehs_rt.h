/* C ABI of the real-time core: the proposed HGESO + nonlinear-gain backstepping controller
 * (ehs::rt::HgesoBacksteppingController) for PLC and embedded hosts. Plain C99.
 *
 *   ehs_rt_params p;
 *   ehs_rt_default_params(&p);            // the paper's settings, Ts = 1 ms
 *   p.reference_frequency_Hz = 2.0;
 *   char err[256];
 *   ehs_rt_controller* c = NULL;
 *   if (ehs_rt_create(&p, &c, err, sizeof err) != EHS_RT_OK) { puts(err); return 1; }
 *   for (;;) {                            // every Ts, in the real-time task
 *     ehs_rt_input in = {t, y, NAN};       // time stamp [s], position [m], load pressure (unused)
 *     ehs_rt_output out;
 *     ehs_rt_status s = ehs_rt_step(c, &in, &out);   // never blocks, allocates or fails hard
 *     write_valve_current(out.current_mA);           // always finite, within +-rated current
 *   }
 *   ehs_rt_destroy(c);
 *
 * Status codes mirror ehs::rt::Status (>= 0: a command was computed; < 0: the sample was rejected
 * and the safe current of the fault policy was output), plus setup errors below -99.
 * Link with the static libraries ehs_rt and ehs_model and the C++ runtime (-lstdc++ -lm).
 */
#ifndef EHS_RT_H
#define EHS_RT_H

#include <stddef.h>

#ifdef __cplusplus
extern "C" {
#endif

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
  EHS_RT_NON_FINITE_PRESSURE = -4,  /* (not used by this controller) */
  EHS_RT_NON_FINITE_COMMAND = -5,   /* internal: the law gave NaN, the held current was output */
  EHS_RT_TIME_JUMP = -6,            /* time stamp > 10.5 periods after the last accepted one (rejected) */
  EHS_RT_INVALID_PARAMS = -100,     /* ehs_rt_create: parameters rejected, see the message */
  EHS_RT_NULL_ARGUMENT = -101,      /* a required pointer was NULL */
  EHS_RT_OUT_OF_MEMORY = -102       /* ehs_rt_create: allocation failed */
} ehs_rt_status;

typedef enum ehs_rt_reference_kind {
  EHS_RT_REFERENCE_SINE = 0,          /* offset + amplitude sin(2 pi f t + phase) */
  EHS_RT_REFERENCE_SMOOTHED_STEP = 1  /* offset -> offset + amplitude at step_time, 4th-order filter */
} ehs_rt_reference_kind;

/* All settings, SI units, current in mA. Fill with ehs_rt_default_params() first. */
typedef struct ehs_rt_params {
  /* nominal plant, Table I */
  double m_kg, k_N_per_m, b_Ns_per_m, Cd, Ap_m2, beta_e_Pa, Vt_m3, Cil_m5_per_Ns, Cel_m5_per_Ns, w_m,
      rho_kg_per_m3, kv_m_per_mA, Ps_Pa;
  /* law (55) and nonlinear gain (13) */
  double k1, k2, k3, k4, v, kd_max_rad_s;
  /* reference */
  int reference_kind; /* ehs_rt_reference_kind */
  double reference_amplitude_m, reference_frequency_Hz, reference_phase_rad, reference_offset_m,
      reference_step_time_s, reference_filter_bandwidth_rad_s;
  /* sampling, observer, limits, fault policy */
  double sample_time_s;
  double observer_bandwidth_rad_s;
  double observer_gains[4]; /* current-estimator gains Lc; all NaN = design from the bandwidth */
  double rated_current_mA;
  double stroke_m;
  double kappa;             /* (k3 + k_d) Ts <= kappa */
  double law_lead_samples;  /* law evaluated this many periods ahead (0.5: ZOH mean delay) */
  double fault_decay_s;
  int reinit_after_faults;
} ehs_rt_params;

typedef struct ehs_rt_input {
  double time_s;           /* sample time stamp, strictly increasing */
  double position_m;       /* measured piston position */
  double load_pressure_Pa; /* optional, NaN = not measured (ignored by this controller) */
} ehs_rt_input;

typedef struct ehs_rt_output {
  double current_mA;  /* valve command, finite, within +-rated_current_mA */
  double reference_m; /* x1d at this sample */
  double z_hat[4];    /* observer estimates z1, z2, z3, d */
  double k_d;         /* nonlinear gain used */
  ehs_rt_status status;
} ehs_rt_output;

typedef struct ehs_rt_controller ehs_rt_controller; /* opaque */

/* Fills p with the defaults of ehs::rt::HgesoControllerParams. */
void ehs_rt_default_params(ehs_rt_params* p);

/* Validates p and creates a controller. On EHS_RT_INVALID_PARAMS the message naming the field and
 * the rule is written to err (NUL-terminated, truncated to err_size; err may be NULL) and *out is
 * set to NULL. */
ehs_rt_status ehs_rt_create(const ehs_rt_params* p, ehs_rt_controller** out, char* err, size_t err_size);

/* One sample. Never allocates; returns the status also written to out->status. If c or in is NULL
 * and out is not, out is still written: current 0 mA, every field 0, status EHS_RT_NULL_ARGUMENT. */
ehs_rt_status ehs_rt_step(ehs_rt_controller* c, const ehs_rt_input* in, ehs_rt_output* out);

/* Back to the state before the first sample. */
void ehs_rt_reset(ehs_rt_controller* c);

/* Frees the controller (NULL is allowed). */
void ehs_rt_destroy(ehs_rt_controller* c);

/* "ok", "saturated", ..., "invalid_params"; never NULL. */
const char* ehs_rt_status_name(ehs_rt_status s);

#ifdef __cplusplus
}
#endif

#endif /* EHS_RT_H */

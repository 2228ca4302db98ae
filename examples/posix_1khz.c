/* SPDX-License-Identifier: BSD-3-Clause */
/* A 1 kHz real-time task on POSIX, in C99, around the C ABI of the real-time core (ehs_rt.h):
 *
 *   - SCHED_FIFO (priority 80) and mlockall() are tried; without the privilege the task runs on
 *     at normal priority and says so (timing is then best effort);
 *   - the period is kept with clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME) on absolute
 *     deadlines (no drift); a wake-up later than one period is an overrun: it is counted, the
 *     missed deadlines are skipped, and the controller sees the real time stamp (it reports
 *     EHS_RT_LATE_SAMPLE and propagates over the actual interval);
 *   - every sample streams a jerk-limited point-to-point setpoint (position, velocity,
 *     acceleration, jerk; 0 -> 20 mm -> -10 mm, |v| <= 0.1 m/s, |a| <= 1 m/s^2, |j| <= 20 m/s^3)
 *     into the proposed controller, and every ehs_rt_status is handled;
 *   - halfway, a new gain k1 is handed over with ehs_rt_update_params (in a real system from a
 *     non-real-time thread; it takes effect at the next sample, without allocation in the step).
 *
 * The I/O layer (io_read_position, io_write_current) is a STUB: it runs a simulated plant (the
 * nominal model (1)-(6) without friction or load, midpoint rule at 10 us) over the real elapsed
 * time. On a rig, replace the two functions marked "REAL HARDWARE" by the ADC read and the DAC
 * write, and nothing else.
 *
 * Usage: posix_1khz [DURATION_S [STALL_MS]]   (default 1 s, no stall). STALL_MS > 0 stalls the
 * task once, at 0.3 s, for that long (a stand-in for a long computation), to show the overrun
 * path. Prints a summary; exits 0 if the move was tracked (every command finite and within the
 * rated current, |error| < 2 mm throughout, < 0.2 mm at the end; with a stall, the overrun was
 * detected and the controller reported the late sample) and 1 otherwise. Other overruns (a
 * loaded machine) are reported, not failures.
 * Build against an installed ehs (docs/packaging.md; the installed copy is under share/ehs/examples):
 *   cc -std=c99 posix_1khz.c $(pkg-config --cflags --libs ehs-rt) -lm -o posix_1khz
 * with PKG_CONFIG_PATH=<prefix>/lib/pkgconfig; it runs without LD_LIBRARY_PATH. In this build:
 * tests/release/examples.cmake. */
#define _POSIX_C_SOURCE 200809L

#include <errno.h>
#include <math.h>
#include <sched.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/mman.h>
#include <time.h>

#include "ehs/rt/ehs_rt.h"

#define PERIOD_NS 1000000L /* 1 kHz */

/* ---- jerk-limited point-to-point profile (the host's motion planner, not the core) -------- */

typedef struct {
  double p0, t0, dir;
  double dur[7], jerk[7];
} move_t;

typedef struct {
  double p, v, a, j;
} sample_t;

static void move_phases(double v, double a_max, double j_max, double* Tj, double* Tc) {
  *Tj = a_max / j_max;
  if (v * j_max < a_max * a_max) { /* a_max not reached */
    *Tj = sqrt(v / j_max);
    *Tc = 0.0;
  } else {
    *Tc = v / a_max - *Tj;
  }
}

/* Rest-to-rest move p0 -> p1 from t0: 7 segments of constant jerk, fastest within the limits. */
static void move_init(move_t* m, double p0, double p1, double t0, double v_max, double a_max, double j_max) {
  const double D = fabs(p1 - p0);
  double v = v_max, Tj, Tc, Tv;
  int i;
  m->p0 = p0;
  m->t0 = t0;
  m->dir = p1 >= p0 ? 1.0 : -1.0;
  move_phases(v, a_max, j_max, &Tj, &Tc);
  if (v * (2.0 * Tj + Tc) > D) { /* no cruise at v_max: bisect the peak speed */
    double lo = 0.0, hi = v_max;
    for (i = 0; i < 200; ++i) {
      v = 0.5 * (lo + hi);
      move_phases(v, a_max, j_max, &Tj, &Tc);
      if (v * (2.0 * Tj + Tc) > D) hi = v; else lo = v;
    }
    v = lo;
    move_phases(v, a_max, j_max, &Tj, &Tc);
  }
  Tv = (D > 0.0 && v > 0.0) ? D / v - (2.0 * Tj + Tc) : 0.0;
  if (Tv < 0.0) Tv = 0.0;
  {
    const double d[7] = {Tj, Tc, Tj, Tv, Tj, Tc, Tj};
    const double j[7] = {j_max, 0.0, -j_max, 0.0, -j_max, 0.0, j_max};
    for (i = 0; i < 7; ++i) {
      m->dur[i] = D > 0.0 ? d[i] : 0.0;
      m->jerk[i] = j[i];
    }
  }
}

static double move_end(const move_t* m) {
  double t = m->t0;
  int i;
  for (i = 0; i < 7; ++i) t += m->dur[i];
  return t;
}

static sample_t move_at(const move_t* m, double t) {
  sample_t s = {0.0, 0.0, 0.0, 0.0};
  double tau = t - m->t0;
  int i;
  if (tau > 0.0) {
    for (i = 0; i < 7; ++i) {
      const double h = tau < m->dur[i] ? tau : m->dur[i];
      const double j = m->jerk[i];
      s.p += h * (s.v + h * (0.5 * s.a + h * j / 6.0));
      s.v += h * (s.a + 0.5 * h * j);
      s.a += h * j;
      s.j = j;
      tau -= h;
      if (tau <= 0.0) break;
    }
    if (tau > 0.0) s.j = 0.0; /* after the end: at rest */
  }
  s.p = m->p0 + m->dir * s.p;
  s.v *= m->dir;
  s.a *= m->dir;
  s.j *= m->dir;
  return s;
}

/* ---- I/O layer: STUB with a simulated plant ------------------------------------------------ */

typedef struct {
  double x1, x2, pl; /* position [m], velocity [m/s], load pressure [Pa] */
} plant_t;

static plant_t g_plant;
static ehs_rt_params g_model; /* the plant's coefficients (the controller's nominal ones) */
static double g_current_mA;   /* what the "DAC" holds */

static void plant_rhs(const plant_t* s, double u, plant_t* d) {
  const ehs_rt_params* p = &g_model;
  const double ctl = p->Cil_m5_per_Ns + 0.5 * p->Cel_m5_per_Ns;
  const double drop = p->Ps_Pa - (u > 0 ? 1.0 : (u < 0 ? -1.0 : 0.0)) * s->pl;
  const double q = p->Cd * p->w_m * p->kv_m_per_mA * u * sqrt((drop > 0 ? drop : 0) / p->rho_kg_per_m3);
  d->x1 = s->x2;
  d->x2 = (-p->k_N_per_m * s->x1 - p->b_Ns_per_m * s->x2 + p->Ap_m2 * s->pl) / p->m_kg;
  d->pl = 4.0 * p->beta_e_Pa / p->Vt_m3 * (q - p->Ap_m2 * s->x2 - ctl * s->pl);
}

/* The plant under the held current over dt seconds (midpoint rule, steps of at most 10 us). */
static void plant_advance(double dt) {
  int n = (int)ceil(dt / 1e-5), i;
  double h;
  if (n < 1) n = 1;
  if (n > 100000) n = 100000;
  h = dt / n;
  for (i = 0; i < n; ++i) {
    plant_t k1, mid, k2;
    plant_rhs(&g_plant, g_current_mA, &k1);
    mid.x1 = g_plant.x1 + 0.5 * h * k1.x1;
    mid.x2 = g_plant.x2 + 0.5 * h * k1.x2;
    mid.pl = g_plant.pl + 0.5 * h * k1.pl;
    plant_rhs(&mid, g_current_mA, &k2);
    g_plant.x1 += h * k2.x1;
    g_plant.x2 += h * k2.x2;
    g_plant.pl += h * k2.pl;
  }
}

/* REAL HARDWARE: read the position ADC here (and convert to metres). The stub advances the
 * simulated plant over the time since the last read and returns its position. */
static double io_read_position(double elapsed_s) {
  plant_advance(elapsed_s);
  return g_plant.x1;
}

/* REAL HARDWARE: write the valve current to the DAC here. */
static void io_write_current(double current_mA) { g_current_mA = current_mA; }

/* ---- the task -------------------------------------------------------------------------------- */

static double ts_seconds(const struct timespec* t) { return (double)t->tv_sec + 1e-9 * (double)t->tv_nsec; }

static void ts_add_ns(struct timespec* t, long ns) {
  t->tv_nsec += ns;
  while (t->tv_nsec >= 1000000000L) {
    t->tv_nsec -= 1000000000L;
    t->tv_sec += 1;
  }
}

static long ts_diff_ns(const struct timespec* a, const struct timespec* b) { /* a - b */
  return (long)(a->tv_sec - b->tv_sec) * 1000000000L + (a->tv_nsec - b->tv_nsec);
}

int main(int argc, char** argv) {
  const double duration_s = argc > 1 ? atof(argv[1]) : 1.0;
  const double stall_ms = argc > 2 ? atof(argv[2]) : 0.0;
  int stalled = 0;
  ehs_rt_params p;
  ehs_rt_controller* c = NULL;
  char err[256];
  move_t m1, m2;
  struct sched_param sp;
  struct timespec start, deadline, now;
  int realtime = 0, locked = 0, updated = 0;
  long samples = 0, overruns = 0, missed = 0, max_late_ns = 0;
  long count_ok = 0, count_saturated = 0, count_recovered = 0, count_late = 0, count_early = 0, count_disabled = 0;
  long count_rejected = 0, count_other = 0;
  double max_err = 0.0, last_err = 0.0, t_prev = 0.0;
  int bad_command = 0;

  if (!(duration_s > 0.0 && duration_s <= 60.0)) {
    fprintf(stderr, "posix_1khz: DURATION_S must be in (0, 60] s (got %s)\n", argv[1]);
    return 2;
  }
  if (!(stall_ms >= 0.0 && stall_ms <= 9.0)) { /* longer than 10.5 periods would be a time jump */
    fprintf(stderr, "posix_1khz: STALL_MS must be in [0, 9] ms (got %s)\n", argv[2]);
    return 2;
  }
  ehs_rt_default_params(&p);
  g_model = p;
  if (ehs_rt_create(&p, &c, err, sizeof err) != EHS_RT_OK) {
    fprintf(stderr, "posix_1khz: ehs_rt_create: %s\n", err);
    return 1;
  }
  move_init(&m1, 0.0, 0.020, 0.05, 0.1, 1.0, 20.0);
  move_init(&m2, 0.020, -0.010, move_end(&m1) + 0.1, 0.1, 1.0, 20.0);

  /* Real-time scheduling and locked memory, if permitted; otherwise best effort. */
  memset(&sp, 0, sizeof sp);
  sp.sched_priority = 80;
  if (sched_setscheduler(0, SCHED_FIFO, &sp) == 0) {
    realtime = 1;
  } else {
    printf("posix_1khz: SCHED_FIFO not permitted (%s): running at normal priority, timing best effort\n",
           strerror(errno));
  }
  if (mlockall(MCL_CURRENT | MCL_FUTURE) == 0) locked = 1;

  clock_gettime(CLOCK_MONOTONIC, &start);
  deadline = start;
  for (;;) {
    ehs_rt_input in;
    ehs_rt_output out;
    ehs_rt_status s;
    sample_t r;
    double t;
    long late;

    /* The sample: wake at the absolute deadline, read the time and the position. */
    while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &deadline, NULL) == EINTR) {
    }
    clock_gettime(CLOCK_MONOTONIC, &now);
    late = ts_diff_ns(&now, &deadline);
    if (late > max_late_ns) max_late_ns = late;
    t = ts_seconds(&now) - ts_seconds(&start);
    if (t > duration_s) break;
    if (late >= PERIOD_NS) { /* overrun: skip the deadlines already missed */
      const long n = late / PERIOD_NS;
      ++overruns;
      missed += n;
      ts_add_ns(&deadline, n * PERIOD_NS);
    }
    ts_add_ns(&deadline, PERIOD_NS);

    ehs_rt_default_input(&in);
    in.time_s = t;
    in.position_m = io_read_position(t - t_prev);
    t_prev = t;
    r = t < move_end(&m1) + 0.05 ? move_at(&m1, t) : move_at(&m2, t);
    in.setpoint_m = r.p;
    in.setpoint_velocity_m_s = r.v;
    in.setpoint_acceleration_m_s2 = r.a;
    in.setpoint_jerk_m_s3 = r.j;

    out.struct_size = sizeof out;
    s = ehs_rt_step(c, &in, &out);
    io_write_current(out.current_mA); /* always finite and within the rated current */
    ++samples;
    switch (s) {
      case EHS_RT_OK: ++count_ok; break;
      case EHS_RT_SATURATED: ++count_saturated; break;     /* clipped: the move asks too much */
      case EHS_RT_RECOVERED: ++count_recovered; break;     /* back after rejected samples */
      case EHS_RT_LATE_SAMPLE: ++count_late; break;        /* after an overrun */
      case EHS_RT_EARLY_SAMPLE: ++count_early; break;
      case EHS_RT_DISABLED: ++count_disabled; break;       /* not used here: enabled throughout */
      case EHS_RT_NON_FINITE_POSITION:                     /* a sensor fault: the safe current was output */
      case EHS_RT_OUT_OF_STROKE:
      case EHS_RT_TIME_NOT_ADVANCING:
      case EHS_RT_NON_FINITE_PRESSURE:
      case EHS_RT_NON_FINITE_COMMAND:
      case EHS_RT_TIME_JUMP: ++count_rejected; break;
      case EHS_RT_INVALID_PARAMS:   /* setup statuses: never returned by a step with valid arguments */
      case EHS_RT_NULL_ARGUMENT:
      case EHS_RT_OUT_OF_MEMORY:
      case EHS_RT_BAD_STRUCT_SIZE:
      default:
        ++count_other;
        io_write_current(0.0); /* the host's own safe state */
        break;
    }
    if (!isfinite(out.current_mA) || fabs(out.current_mA) > p.rated_current_mA) bad_command = 1;
    last_err = g_plant.x1 - r.p;
    if (fabs(last_err) > max_err) max_err = fabs(last_err);

    if (stall_ms > 0.0 && !stalled && t >= 0.3) { /* the injected long computation */
      struct timespec d;
      d.tv_sec = 0;
      d.tv_nsec = (long)(stall_ms * 1e6);
      nanosleep(&d, NULL);
      stalled = 1;
    }

    /* Halfway: a new k1, handed over for the next sample (normally from a non-RT thread). */
    if (!updated && t >= 0.5 * duration_s) {
      ehs_rt_params q = p;
      q.k1 = 1.2 * p.k1;
      if (ehs_rt_update_params(c, &q, err, sizeof err) == EHS_RT_OK) updated = 1;
    }
  }

  printf("posix_1khz: %ld samples in %.3f s (%s, memory %s): %ld overruns (%ld periods missed), max wake-up "
         "latency %.1f us\n",
         samples, duration_s, realtime ? "SCHED_FIFO" : "normal priority", locked ? "locked" : "not locked", overruns,
         missed, max_late_ns * 1e-3);
  printf("posix_1khz: status ok %ld, saturated %ld, recovered %ld, late %ld, early %ld, disabled %ld, rejected %ld, "
         "other %ld; k1 update %s\n",
         count_ok, count_saturated, count_recovered, count_late, count_early, count_disabled, count_rejected,
         count_other, updated ? "taken" : "not made");
  printf("posix_1khz: 0 -> 20 mm -> -10 mm: max |error| %.1f um, final error %.1f um\n", max_err * 1e6,
         last_err * 1e6);
  ehs_rt_destroy(c);
  if (bad_command || count_other > 0 || !(max_err < 2e-3) || !(fabs(last_err) < 2e-4) || !updated ||
      samples < (long)(0.5 * duration_s * 1000.0) || (stalled && (overruns < 1 || count_late < 1))) {
    fprintf(stderr, "posix_1khz: FAILED\n");
    return 1;
  }
  return 0;
}

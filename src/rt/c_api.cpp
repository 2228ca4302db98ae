// C ABI (ehs_rt.h) over HgesoBacksteppingController. No exception crosses the boundary.
#include "ehs/rt/ehs_rt.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>

#include "ehs/rt/hgeso_controller.hpp"

using ehs::rt::Status;

static_assert(EHS_RT_OK == static_cast<int>(Status::Ok));
static_assert(EHS_RT_SATURATED == static_cast<int>(Status::Saturated));
static_assert(EHS_RT_RECOVERED == static_cast<int>(Status::Recovered));
static_assert(EHS_RT_NON_FINITE_POSITION == static_cast<int>(Status::NonFinitePosition));
static_assert(EHS_RT_OUT_OF_STROKE == static_cast<int>(Status::OutOfStroke));
static_assert(EHS_RT_TIME_NOT_ADVANCING == static_cast<int>(Status::TimeNotAdvancing));
static_assert(EHS_RT_NON_FINITE_PRESSURE == static_cast<int>(Status::NonFinitePressure));
static_assert(EHS_RT_NON_FINITE_COMMAND == static_cast<int>(Status::NonFiniteCommand));
static_assert(EHS_RT_LATE_SAMPLE == static_cast<int>(Status::LateSample));
static_assert(EHS_RT_EARLY_SAMPLE == static_cast<int>(Status::EarlySample));
static_assert(EHS_RT_DISABLED == static_cast<int>(Status::Disabled));
static_assert(EHS_RT_TIME_JUMP == static_cast<int>(Status::TimeJump));

struct ehs_rt_controller {
  explicit ehs_rt_controller(const ehs::rt::HgesoControllerParams& p) : impl(p) {}
  ehs::rt::HgesoBacksteppingController impl;
};

namespace {

ehs::rt::HgesoControllerParams to_cpp(const ehs_rt_params& c) {
  ehs::rt::HgesoControllerParams p;
  auto& q = p.plant;
  q.m_kg = c.m_kg;
  q.k_N_per_m = c.k_N_per_m;
  q.b_Ns_per_m = c.b_Ns_per_m;
  q.Cd = c.Cd;
  q.Ap_m2 = c.Ap_m2;
  q.beta_e_Pa = c.beta_e_Pa;
  q.Vt_m3 = c.Vt_m3;
  q.Cil_m5_per_Ns = c.Cil_m5_per_Ns;
  q.Cel_m5_per_Ns = c.Cel_m5_per_Ns;
  q.w_m = c.w_m;
  q.rho_kg_per_m3 = c.rho_kg_per_m3;
  q.kv_m_per_mA = c.kv_m_per_mA;
  q.Ps_Pa = c.Ps_Pa;
  p.gains.k1 = c.k1;
  p.gains.k2 = c.k2;
  p.gains.k3 = c.k3;
  p.gains.k4 = c.k4;
  p.gains.v = c.v;
  p.gains.kd_max_rad_s = c.kd_max_rad_s;
  p.reference.kind = c.reference_kind == EHS_RT_REFERENCE_SMOOTHED_STEP ? ehs::rt::ReferenceKind::SmoothedStep
                                                                         : ehs::rt::ReferenceKind::Sine;
  p.reference.amplitude_m = c.reference_amplitude_m;
  p.reference.frequency_Hz = c.reference_frequency_Hz;
  p.reference.phase_rad = c.reference_phase_rad;
  p.reference.offset_m = c.reference_offset_m;
  p.reference.step_time_s = c.reference_step_time_s;
  p.reference.filter_bandwidth_rad_s = c.reference_filter_bandwidth_rad_s;
  p.axis.sample_time_s = c.sample_time_s;
  p.observer.bandwidth_rad_s = c.observer_bandwidth_rad_s;
  for (int i = 0; i < 4; ++i) p.observer.gains[static_cast<std::size_t>(i)] = c.observer_gains[i];
  p.axis.rated_current_mA = c.rated_current_mA;
  p.axis.stroke_m = c.stroke_m;
  p.kappa = c.kappa;
  p.law_lead_samples = c.law_lead_samples;
  p.axis.fault_decay_s = c.fault_decay_s;
  p.axis.reinit_after_faults = c.reinit_after_faults;
  return p;
}

void write_error(char* err, std::size_t n, const char* msg) {
  if (err == nullptr || n == 0) return;
  std::snprintf(err, n, "%s", msg);
}

}  // namespace

extern "C" {

void ehs_rt_default_params(ehs_rt_params* c) {
  if (c == nullptr) return;
  const ehs::rt::HgesoControllerParams p;
  const auto& q = p.plant;
  std::memset(c, 0, sizeof *c);
  c->m_kg = q.m_kg;
  c->k_N_per_m = q.k_N_per_m;
  c->b_Ns_per_m = q.b_Ns_per_m;
  c->Cd = q.Cd;
  c->Ap_m2 = q.Ap_m2;
  c->beta_e_Pa = q.beta_e_Pa;
  c->Vt_m3 = q.Vt_m3;
  c->Cil_m5_per_Ns = q.Cil_m5_per_Ns;
  c->Cel_m5_per_Ns = q.Cel_m5_per_Ns;
  c->w_m = q.w_m;
  c->rho_kg_per_m3 = q.rho_kg_per_m3;
  c->kv_m_per_mA = q.kv_m_per_mA;
  c->Ps_Pa = q.Ps_Pa;
  c->k1 = p.gains.k1;
  c->k2 = p.gains.k2;
  c->k3 = p.gains.k3;
  c->k4 = p.gains.k4;
  c->v = p.gains.v;
  c->kd_max_rad_s = p.gains.kd_max_rad_s;
  c->reference_kind = p.reference.kind == ehs::rt::ReferenceKind::SmoothedStep ? EHS_RT_REFERENCE_SMOOTHED_STEP
                                                                                : EHS_RT_REFERENCE_SINE;
  c->reference_amplitude_m = p.reference.amplitude_m;
  c->reference_frequency_Hz = p.reference.frequency_Hz;
  c->reference_phase_rad = p.reference.phase_rad;
  c->reference_offset_m = p.reference.offset_m;
  c->reference_step_time_s = p.reference.step_time_s;
  c->reference_filter_bandwidth_rad_s = p.reference.filter_bandwidth_rad_s;
  c->sample_time_s = p.axis.sample_time_s;
  c->observer_bandwidth_rad_s = p.observer.bandwidth_rad_s;
  for (int i = 0; i < 4; ++i) c->observer_gains[i] = p.observer.gains[static_cast<std::size_t>(i)];
  c->rated_current_mA = p.axis.rated_current_mA;
  c->stroke_m = p.axis.stroke_m;
  c->kappa = p.kappa;
  c->law_lead_samples = p.law_lead_samples;
  c->fault_decay_s = p.axis.fault_decay_s;
  c->reinit_after_faults = p.axis.reinit_after_faults;
}

ehs_rt_status ehs_rt_create(const ehs_rt_params* p, ehs_rt_controller** out, char* err, std::size_t err_size) {
  if (out != nullptr) *out = nullptr;
  if (p == nullptr || out == nullptr) {
    write_error(err, err_size, "ehs_rt_create: params and out must not be NULL");
    return EHS_RT_NULL_ARGUMENT;
  }
  if (p->reference_kind != EHS_RT_REFERENCE_SINE && p->reference_kind != EHS_RT_REFERENCE_SMOOTHED_STEP) {
    write_error(err, err_size, "reference_kind: must be 0 (sine) or 1 (smoothed step)");
    return EHS_RT_INVALID_PARAMS;
  }
  try {
    const ehs::rt::HgesoControllerParams cpp = to_cpp(*p);
    if (const std::string e = cpp.validate(); !e.empty()) {
      write_error(err, err_size, e.c_str());
      return EHS_RT_INVALID_PARAMS;
    }
    *out = new ehs_rt_controller(cpp);
  } catch (const std::bad_alloc&) {
    write_error(err, err_size, "ehs_rt_create: out of memory");
    return EHS_RT_OUT_OF_MEMORY;
  } catch (const std::exception& e) {
    write_error(err, err_size, e.what());
    return EHS_RT_INVALID_PARAMS;
  }
  write_error(err, err_size, "");
  return EHS_RT_OK;
}

ehs_rt_status ehs_rt_step(ehs_rt_controller* c, const ehs_rt_input* in, ehs_rt_output* out) {
  if (c == nullptr || in == nullptr || out == nullptr) {
    if (out != nullptr) {
      std::memset(out, 0, sizeof *out);
      out->status = EHS_RT_NULL_ARGUMENT;
    }
    return EHS_RT_NULL_ARGUMENT;
  }
  ehs::rt::AxisInput ai;
  ai.time_s = in->time_s;
  ai.position_m = in->position_m;
  ai.load_pressure_Pa = in->load_pressure_Pa;
  ehs::rt::AxisOutput ao;
  const Status s = c->impl.step(ai, ao);
  out->current_mA = ao.current_mA;
  out->reference_m = ao.reference_m;
  for (int i = 0; i < 4; ++i) out->z_hat[i] = ao.z_hat[i];
  out->k_d = ao.k_d;
  out->status = static_cast<ehs_rt_status>(static_cast<int>(s));
  return out->status;
}

void ehs_rt_reset(ehs_rt_controller* c) {
  if (c != nullptr) c->impl.reset();
}

void ehs_rt_destroy(ehs_rt_controller* c) { delete c; }

const char* ehs_rt_status_name(ehs_rt_status s) {
  switch (s) {
    case EHS_RT_INVALID_PARAMS: return "invalid_params";
    case EHS_RT_NULL_ARGUMENT: return "null_argument";
    case EHS_RT_OUT_OF_MEMORY: return "out_of_memory";
    default: return ehs::rt::status_name(static_cast<Status>(static_cast<int>(s)));
  }
}

}  // extern "C"

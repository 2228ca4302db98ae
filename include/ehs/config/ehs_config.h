/* SPDX-License-Identifier: BSD-3-Clause */
/* C ABI of the ehs configuration library (libehs_config, docs/packaging.md): a real-time
 * controller of ehs_rt.h created from a scenario TOML text or a JSON text with the same keys
 * (controller.type, controller.*, observer.*, plant.*, axis.*, reference.*, backstepping.*,
 * pid.*, ladrc.*, p_vff.*; a scenario's simulation sections are skipped). Plain C99.
 *
 *   char err[512];
 *   ehs_rt_controller* c = NULL;
 *   if (ehs_config_create_from_toml(text, &c, err, sizeof err) != EHS_RT_OK) { puts(err); return 1; }
 *   ... ehs_rt_step(c, &in, &out) every Ts ...
 *   ehs_rt_destroy(c);
 *
 * The controller is the one ehs_rt_create / ehs_rt_create_backstepping / _pid / _ladrc / _p_vff makes from
 * the same parameters (the configuration is translated into those structs and passed to them).
 * A refused setting returns EHS_RT_INVALID_PARAMS with the message `ehs run` gives for the same
 * file without its file-name prefix: "KEY: must be RULE (got VALUE)". Nothing is allocated or
 * kept on failure; *out is NULL. Link with -lehs_config -lehs_rt (pkg-config ehs-config). */
#ifndef EHS_CONFIG_H
#define EHS_CONFIG_H

#include <stddef.h>

#include "ehs/rt/ehs_rt.h"

#ifdef __cplusplus
extern "C" {
#endif

/* text: NUL-terminated UTF-8. err may be NULL; the message is NUL-terminated and truncated to err_size. */
ehs_rt_status ehs_config_create_from_toml(const char* text, ehs_rt_controller** out, char* err, size_t err_size);
ehs_rt_status ehs_config_create_from_json(const char* text, ehs_rt_controller** out, char* err, size_t err_size);

#ifdef __cplusplus
}
#endif

#endif /* EHS_CONFIG_H */

/**
 * @file controller.h
 * @brief The controller a port calls at the control rate.
 *
 *     mrs_controller_init(&ctrl, &cfg);           // cfg may live in flash
 *     every period:
 *         mrs_controller_step(&ctrl, &sensors, &out);   // or the split form:
 *         mrs_controller_sample(&ctrl, &sensors, &out); // short: sample -> current
 *         ... write out.current to the driver ...
 *         mrs_controller_background(&ctrl);            // observer prediction, before the next sample
 *     at the monitor rate (100 Hz by default), whenever new readings arrive:
 *         mrs_controller_monitor(&ctrl, &monitor);     // force, a_seat: range checks, held
 *
 * Chain (paper Fig. 11, DOMAIN.md sections 4-5): supervisor check ->
 * absolute-motion estimator (floor accelerometer + v_rel) and hysteresis
 * observer (deflection, through its play) -> force law (the comfort law on the
 * seat state rebuilt from the sensors: comfort.h; ADRC or PID on the estimated
 * absolute seat displacement; or a constant current) -> with cfg.idle, 0 A
 * where the demand is not dissipative or 0 A gives it already -> semi-active
 * limiter -> inverse (analytic Bouc-Wen, or a compiled ANFIS model: anfis.h) -> the
 * driver lag's inverse (driver.h) -> supervisor output (fail-safe,
 * [0, I_max], slew limit), which the driver model follows.
 * ADRC and PID see the LIMITED force (mrs_controller_background).
 *
 * How each input is obtained: x_rel from the linkage potentiometer, v_rel its
 * filtered derivative, a_floor and a_seat from the cab-floor and cushion
 * accelerometers, every period (mrs_sensors_t); the absolute seat motion the
 * laws need is estimated (absmotion.h), the operator's compression rebuilt from
 * the seat acceleration and the damper's model force (comfort.h); nothing
 * absolute is measured. The damper force (mrs_monitor_t, a load cell) is
 * checked for plausibility only, at the slower monitor rate: the supervisor
 * holds its outcome between readings and goes to fail-safe when none came for
 * monitor_limit periods.
 */
#ifndef MRS_CONTROLLER_H
#define MRS_CONTROLLER_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/status.h"
#include "mrs/absmotion.h"
#include "mrs/adrc.h"
#include "mrs/anfis.h"
#include "mrs/comfort.h"
#include "mrs/sky.h"
#include "mrs/damper.h"
#include "mrs/driver.h"
#include "mrs/hysteresis.h"
#include "mrs/lookup.h"
#include "mrs/pid.h"
#include "mrs/signals.h"
#include "mrs/supervisor.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Force laws. */
/** Layout of mrs_controller_cfg_t and mrs_ecu_cfg_t: bumped with any change of their fields; a generated
 * configuration (mrs_config_default.c) made for another layout refuses to compile. */
#define MRS_CONFIG_LAYOUT 3

#define MRS_LAW_PASSIVE 0u /**< constant current passive_current */
#define MRS_LAW_ADRC 1u
#define MRS_LAW_PID 2u
#define MRS_LAW_COMFORT 3u /**< comfort.h: LQG gains, or skyhook/hybrid */
#define MRS_LAW_SKY 4u     /**< sky.h: the adaptive skyhook (severity bands, end zone, the operator's mass) */

/** Inverse models. */
#define MRS_INVERSE_ANALYTIC 0u /**< solve the Bouc-Wen force for the current (damper.h) */
#define MRS_INVERSE_ANFIS 1u    /**< a compiled ANFIS model (anfis.h); cfg.anfis must be set */
#define MRS_INVERSE_LOOKUP 2u   /**< the lookup-compiled loop-trained ANFIS (lookup.h); cfg.lookup must be set */

/** Full configuration (const-able; designed by mrseat.fw.coefficients.controller_config). */
typedef struct {
    uint8_t law;             /**< MRS_LAW_* */
    uint8_t inverse;         /**< MRS_INVERSE_* */
    uint8_t idle;            /**< 1: the idle rule: 0 A unless the demand is dissipative and more than 0 A
                              *   gives; the limiter and the inverse are skipped where it applies (the ANFIS
                              *   inverse's previous-sample inputs are then those of the last period it ran) */
    int32_t passive_current; /**< for MRS_LAW_PASSIVE, Q15.16 A */
    mrs_adrc_coeffs_t adrc;
    mrs_pid_coeffs_t pid;
    mrs_comfort_coeffs_t comfort;
    mrs_sky_coeffs_t sky;
    mrs_driver_coeffs_t driver;
    mrs_absmotion_coeffs_t est;
    mrs_hyst_coeffs_t hyst;
    mrs_damper_coeffs_t damper;
    mrs_supervisor_cfg_t sup;
    const mrs_anfis_model_t *anfis; /**< for MRS_INVERSE_ANFIS, else NULL */
    const mrs_lookup_t *lookup;     /**< for MRS_INVERSE_LOOKUP, else NULL */
} mrs_controller_cfg_t;

/** Controller instance (caller-owned; no allocation). */
typedef struct {
    const mrs_controller_cfg_t *cfg;
    mrs_adrc_t adrc;
    mrs_pid_t pid;
    mrs_comfort_t comfort;
    mrs_sky_t sky;
    mrs_absmotion_t est;
    mrs_hyst_t hyst;
    mrs_supervisor_t sup;
    int32_t f_desired; /**< limited force of the last sample, for the background part */
    int32_t i_model;   /**< the driver model's fluid current, Q15.16 A (driver.h) */
    bool pending;      /**< a background part is due */
    int32_t v_prev;    /**< v(k-1) for the ANFIS inverse (kept with that inverse only), Q11.20 m/s */
    int32_t f_prev;    /**< f(k-1), the previous desired force (ANFIS inverse only), Q15.16 N */
    bool have_prev;    /**< v_prev and f_prev hold a sample */
} mrs_controller_t;

/** Bind a configuration and reset. */
MRS_MUST_CHECK mrs_status_t mrs_controller_init(mrs_controller_t *c, const mrs_controller_cfg_t *cfg);

/** Back to the state after init. */
MRS_MUST_CHECK mrs_status_t mrs_controller_reset(mrs_controller_t *c);

/** After a sensor sample: the current to command now (short path). */
MRS_MUST_CHECK mrs_status_t mrs_controller_sample(mrs_controller_t *c, const mrs_sensors_t *in, mrs_output_t *out);

/** New plausibility-only readings (any time between samples): range-checked, held until the next ones. */
MRS_MUST_CHECK mrs_status_t mrs_controller_monitor(mrs_controller_t *c, const mrs_monitor_t *m);

/** Before the next sample: the law's prediction with the limited force. */
MRS_MUST_CHECK mrs_status_t mrs_controller_background(mrs_controller_t *c);

/** sample + background. */
MRS_MUST_CHECK mrs_status_t mrs_controller_step(mrs_controller_t *c, const mrs_sensors_t *in, mrs_output_t *out);

#ifdef __cplusplus
}
#endif

#endif /* MRS_CONTROLLER_H */

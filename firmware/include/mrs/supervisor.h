/**
 * @file supervisor.h
 * @brief Safety supervisor: sensor plausibility, timeouts, fail-safe and the current limits.
 *
 * Each period, mrs_supervisor_check() looks at the control sample and sets
 * fault flags: value out of range (deflection, velocity, floor acceleration),
 * implausible rate (deflection step larger than physically possible in one
 * period; the seat acceleration is range-checked with the floor's), stale sample (sample_age beyond the limit), command timeout (no
 * valid enable command for too long). The plausibility-only readings (force,
 * the monitor readings (the damper force) arrive at the slower monitor rate: mrs_supervisor_monitor()
 * range-checks them when they come and the outcome is raised again each period
 * until the next ones; none for more than monitor_limit periods is a fault too
 * (the count starts at reset, so the first may take that long). While any fault is active, or the
 * controller is not enabled, the output is the configured fail-safe current.
 * Faults clear after recover_count consecutive good samples (the caller then
 * restarts the control law bumplessly). mrs_supervisor_output() keeps the
 * current within [0, i_max] and slews it by at most `slew` per period, also
 * on the way to the fail-safe value.
 *
 * Scaling: as formats.h (x Q7.24 m, v Q11.20 m/s, a and F Q15.16, I Q15.16 A);
 * ages and counts in control periods.
 */
#ifndef MRS_SUPERVISOR_H
#define MRS_SUPERVISOR_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/signals.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Fault flags (a bit mask). */
#define MRS_FAULT_X_RANGE 0x0001u     /**< deflection outside [x_min, x_max] */
#define MRS_FAULT_V_RANGE 0x0002u     /**< |relative velocity| > v_max */
#define MRS_FAULT_A_RANGE 0x0004u     /**< |seat or floor acceleration| > a_max */
#define MRS_FAULT_F_RANGE 0x0008u     /**< |measured force| > f_max (the last monitor readings) */
#define MRS_FAULT_X_RATE 0x0010u      /**< deflection step > dx_max in one period */
#define MRS_FAULT_STALE 0x0020u       /**< sensor sample older than stale_limit periods */
#define MRS_FAULT_CMD_TIMEOUT 0x0040u /**< no enable command for cmd_timeout periods */
#define MRS_FAULT_MONITOR_STALE 0x0080u /**< no monitor readings (force) for monitor_limit periods */
/* Not the supervisor's: mrs_ecu_service() (service.h) adds the CAN controller's state to the STATUS frame. */
#define MRS_FAULT_BUS_PASSIVE 0x0100u /**< the CAN controller was error passive (or warning) this period */
#define MRS_FAULT_BUS_OFF 0x0200u     /**< the CAN controller was bus-off this period (recovering) */
/** Faults that make the sensor values unusable for the control law. */
#define MRS_FAULT_SENSOR_MASK 0x003Fu

/** Supervisor states. */
#define MRS_STATE_INIT 0u     /**< no sample yet (its age at 65535): fail-safe current, waiting, not a stale fault */
#define MRS_STATE_RUN 1u      /**< controlling */
#define MRS_STATE_FAILSAFE 2u /**< a fault is active, or not enabled: fail-safe */

/** Supervisor configuration (const-able). */
typedef struct {
    int32_t x_min;          /**< Q7.24 m */
    int32_t x_max;          /**< Q7.24 m */
    int32_t v_max;          /**< Q11.20 m/s, >= 0 */
    int32_t a_max;          /**< Q15.16 m/s^2, >= 0 */
    int32_t f_max;          /**< Q15.16 N, >= 0 */
    int32_t dx_max;         /**< largest plausible deflection step per period, Q7.24 m, >= 0 */
    uint16_t stale_limit;   /**< largest acceptable sample_age, periods */
    uint16_t cmd_timeout;   /**< largest acceptable cmd_age, periods */
    uint16_t recover_count; /**< good samples needed to clear faults */
    uint16_t monitor_limit; /**< largest acceptable age of the monitor readings, periods */
    int32_t i_max;          /**< Q15.16 A */
    int32_t i_failsafe;     /**< fail-safe current, Q15.16 A, in [0, i_max] */
    int32_t slew;           /**< largest current change per period, Q15.16 A, > 0 */
} mrs_supervisor_cfg_t;

/** Supervisor state. */
typedef struct {
    uint16_t faults;  /**< active fault flags */
    uint16_t good;    /**< consecutive good samples while faulted */
    uint8_t state;    /**< MRS_STATE_* */
    bool have_prev;   /**< x_prev is valid */
    int32_t x_prev;   /**< last plausible deflection, Q7.24 m */
    int32_t i_out;    /**< last output current, Q15.16 A */
    uint16_t mon_flags; /**< flags the last monitor readings raised (held until the next ones) */
    uint32_t mon_left;  /**< checks left before the monitor readings are stale: monitor_limit + 1 after
                             new ones (or reset), counting down to 0 */
} mrs_supervisor_t;

void mrs_supervisor_reset(mrs_supervisor_t *s, const mrs_supervisor_cfg_t *cfg);

/**
 * Check one sample. Returns the flags raised by this sample; the active set
 * (with recovery) is in s->faults. *restart is set when control resumes after
 * a fault or at the first good sample (the caller resets the control law).
 */
uint16_t mrs_supervisor_check(mrs_supervisor_t *s, const mrs_supervisor_cfg_t *cfg, const mrs_sensors_t *in,
                              bool *restart);

/** Range-check the plausibility-only readings as they arrive; the outcome holds until the next ones. */
void mrs_supervisor_monitor(mrs_supervisor_t *s, const mrs_supervisor_cfg_t *cfg, const mrs_monitor_t *m);

/** The output current for a requested one: fail-safe if faulted, clamped, slew-limited. */
int32_t mrs_supervisor_output(mrs_supervisor_t *s, const mrs_supervisor_cfg_t *cfg, int32_t i_request);

#ifdef __cplusplus
}
#endif

#endif /* MRS_SUPERVISOR_H */

/**
 * @file ecu.h
 * @brief One complete control period of the CAN-connected damper ECU: frames in, current and frames out.
 *
 *     static mrs_ecu_t ecu;
 *     if (mrs_ecu_init(&ecu, &mrs_ecu_config_default) != MRS_OK) { ... }
 *     // in the control-rate interrupt, one call runs the whole period through the HAL (service.h):
 *     (void)mrs_ecu_service(&ecu, &service);
 *
 * Which is, in this module's calls: every frame received since the last period to mrs_ecu_rx() in the order
 * it arrived (the FORCE frame the plant sent after the last CURRENT, then this period's SENSOR), then
 * mrs_ecu_period(), the current to the driver, the CURRENT frame to the bus, and when tx.status_due
 * mrs_ecu_status() and the STATUS frame. The HIL's ECU node and the offline frames path make the same calls
 * through cffi.
 *
 * In the period the received
 * SENSOR frame's form is checked, it is E2E-checked and decoded (canio.h), the
 * sample goes through mrs_controller_step (supervisor, law, limiter, inverse),
 * and the protected CURRENT frame is built. The FORCE frame comes at
 * the slower monitor rate (100 Hz by default) with the plausibility-only
 * readings: mrs_ecu_rx() hands a usable one to mrs_controller_monitor(), whose
 * outcome the supervisor holds until the next. Every status_every
 * periods (the first in period 0) a STATUS frame is due: a diagnostic at
 * 10 Hz, built by mrs_ecu_status() outside the control step (it reports this
 * period's state and E2E outcomes, so it is built before the next period's
 * frames are received). The three costs, on Cortex-M4 and M0+, are measured
 * by tools/target_cost.py.
 */
#ifndef MRS_ECU_H
#define MRS_ECU_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/canio.h"
#include "mrs/controller.h"

#ifdef __cplusplus
extern "C" {
#endif

#define MRS_ECU_MODE_FAILSAFE 2u /**< CURRENT frame mode when the supervisor is not in MRS_STATE_RUN */
#define MRS_ECU_MODE_RUN 1u      /**< CURRENT frame mode while controlling */

/** The ECU's configuration (generated: mrs_ecu_config_default in mrs_config_default.h). */
typedef struct {
    const mrs_controller_cfg_t *ctrl; /**< the controller's configuration */
    mrs_canio_cfg_t can;              /**< the E2E receivers and state machines */
    uint16_t status_every;            /**< STATUS frame interval, periods (>= 1) */
} mrs_ecu_cfg_t;

typedef struct {
    const mrs_ecu_cfg_t *cfg;  /**< the configuration (not owned) */
    mrs_controller_t ctrl;     /**< the controller */
    mrs_canio_t io;            /**< the CAN side (form checks, E2E receivers, last values, alive counters) */
    mrs_output_t out;          /**< this period's output (current Q15.16 A, forces Q15.16 N, faults, state) */
    uint32_t period;           /**< periods run */
    uint16_t status_countdown; /**< periods until the next STATUS is due (0: this one) */
} mrs_ecu_t;

/** What one period sends. */
typedef struct {
    uint8_t current[8]; /**< the CURRENT frame, always sent */
    bool status_due;    /**< a STATUS frame is due this period: mrs_ecu_status() */
} mrs_ecu_tx_t;

/** Initialise; MRS_ERR_CONFIG for a configuration the controller or the receivers refuse. */
MRS_MUST_CHECK mrs_status_t mrs_ecu_init(mrs_ecu_t *e, const mrs_ecu_cfg_t *cfg);

/** One received frame, any form (canio.h); taken FORCE readings go to mrs_controller_monitor(). */
mrs_rx_status_t mrs_ecu_rx(mrs_ecu_t *e, const mrs_can_frame_t *f);

/** End of the period: sample, controller step, CURRENT frame. */
MRS_MUST_CHECK mrs_status_t mrs_ecu_period(mrs_ecu_t *e, mrs_ecu_tx_t *tx);

/** The protected STATUS frame of the last period (state, faults, E2E outcomes, lost frames). */
MRS_MUST_CHECK mrs_status_t mrs_ecu_status(mrs_ecu_t *e, uint8_t out[8]);

#ifdef __cplusplus
}
#endif

#endif /* MRS_ECU_H */

/**
 * @file canio.h
 * @brief The ECU's CAN side: received frames -> the controller's sensor sample; its output -> frames.
 *
 * Per received frame, mrs_canio_rx_frame() checks the frame's form before its content: a remote frame,
 * an extended (29-bit) identifier, an identifier the ECU does not receive, or a data length other than 8
 * is refused with its own outcome (MRS_RX_*) and counted in form_errors, never padded and never decoded;
 * a remote or short frame on SENSOR's or FORCE's identifier also counts as an error in that frame's E2E
 * state machine. A frame of the right form is E2E-checked (e2e.h: Profile 1 receiver, then the state
 * machine); its values are taken only when its outcome is usable and the state machine is VALID.
 * SENSOR comes every period with what the control law uses; once a period mrs_canio_sample() gives the
 * controller its mrs_sensors_t: fresh (sample_age 0) when SENSOR values were taken this period,
 * otherwise the last values with their age counted up, so the supervisor goes to fail-safe after its
 * stale limit; a period without a usable SENSOR frame is a check without new data for the receiver (its
 * allowed counter jump grows) and, when no SENSOR frame arrived at all, for the state machine. FORCE
 * comes at the slower monitor rate with the plausibility-only readings: taken ones are left in `monitor`
 * (fresh_force set, until the caller has handed them to mrs_controller_monitor() and cleared it: ecu.c
 * does that as the frame arrives); their timeout
 * is the supervisor's monitor_limit. Frame integers become firmware formats with the generated
 * conversions (mrs_frames.h).
 */
#ifndef MRS_CANIO_H
#define MRS_CANIO_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/can_frame.h"
#include "mrs/signals.h"
#include "mrs/e2e.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Outcomes of a received frame: a mrs_e2e_status_t (0..7), or one of these form errors. */
#define MRS_RX_WRONG_DLC 8u    /**< a data length other than the frame's 8 bytes */
#define MRS_RX_EXTENDED 9u     /**< an extended (29-bit) identifier: the ECU's frames are 11-bit */
#define MRS_RX_REMOTE 10u      /**< a remote (RTR) frame */
#define MRS_RX_UNKNOWN_ID 11u  /**< an identifier the ECU does not receive */
typedef uint8_t mrs_rx_status_t;

/** The receivers' configuration (the same for SENSOR and FORCE). */
typedef struct {
    mrs_e2e_rx_cfg_t rx; /**< Profile 1 receiver: initial allowed jump, resynchronisation */
    mrs_e2e_sm_cfg_t sm; /**< the E2E state machine's window and thresholds */
} mrs_canio_cfg_t;

#define MRS_CANIO_SEEN 1u   /**< mrs_canio_t.period: a frame on SENSOR's identifier arrived */
#define MRS_CANIO_USABLE 2u /**< an E2E-usable SENSOR frame arrived */
#define MRS_CANIO_TAKEN 4u  /**< SENSOR values were taken (usable, and the state machine VALID) */

typedef struct {
    const mrs_canio_cfg_t *cfg; /**< the receivers' configuration (not owned) */
    mrs_e2e_rx_t rx_sensor;     /**< E2E receiver of SENSOR */
    mrs_e2e_rx_t rx_force;      /**< E2E receiver of FORCE */
    mrs_e2e_sm_t sm_sensor;     /**< E2E state machine of SENSOR */
    mrs_e2e_sm_t sm_force;      /**< E2E state machine of FORCE */
    mrs_sensors_t last;         /**< last SENSOR values (firmware formats), with the age of the last sample */
    mrs_monitor_t monitor;      /**< last taken FORCE values (firmware formats) */
    uint8_t period;             /**< this period's SENSOR frames so far: MRS_CANIO_SEEN, _USABLE, _TAKEN bits */
    bool have_sensor;           /**< SENSOR values were taken at least once */
    bool fresh_force;           /**< FORCE values taken and not yet handed on: the caller clears it (ecu.c) */
    uint16_t age;               /**< periods since the last fresh sample */
    uint16_t form_errors;       /**< frames refused for their form or identifier (saturating) */
    uint8_t ctr_current;        /**< alive counter of CURRENT */
    uint8_t ctr_status;         /**< alive counter of STATUS */
    mrs_rx_status_t st_sensor;  /**< last outcome on SENSOR (NO_NEW_DATA in a period without one) */
    mrs_rx_status_t st_force;   /**< outcome of the last FORCE frame (NO_NEW_DATA before the first) */
} mrs_canio_t;

/** Whether the configuration is usable (mrs_e2e_rx_cfg_ok, mrs_e2e_sm_cfg_ok). */
bool mrs_canio_cfg_ok(const mrs_canio_cfg_t *cfg);

/** Start with no frame received; cfg must stay valid while io is used. */
void mrs_canio_init(mrs_canio_t *io, const mrs_canio_cfg_t *cfg);

/** Whether an outcome carries data the receiver may use (the state machine decides as well). */
static inline bool mrs_rx_usable(mrs_rx_status_t st)
{
    return (st == (mrs_rx_status_t)MRS_E2E_OK) || (st == (mrs_rx_status_t)MRS_E2E_OK_SOME_LOST);
}

/** One received frame: its form, then E2E; returns its outcome (values taken: see the file comment). */
mrs_rx_status_t mrs_canio_rx_frame(mrs_canio_t *io, const mrs_can_frame_t *f);

/** This period's sample for mrs_controller_step (enable set, cmd_age 0), copied to out. */
void mrs_canio_sample(mrs_canio_t *io, mrs_sensors_t *out);

/** The same sample without a copy: io's last values with this period's age (valid until the next frame). */
const mrs_sensors_t *mrs_canio_sample_in_place(mrs_canio_t *io);

/** The protected CURRENT frame for a current (Q15.16 A) and mode. */
void mrs_canio_current_frame(mrs_canio_t *io, int32_t current_q16, uint8_t mode, uint8_t out[8]);

/** The protected STATUS frame. */
void mrs_canio_status_frame(mrs_canio_t *io, const mrs_output_t *o, uint8_t out[8]);

#ifdef __cplusplus
}
#endif

#endif /* MRS_CANIO_H */

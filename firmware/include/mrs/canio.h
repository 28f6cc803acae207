/**
 * @file canio.h
 * @brief The ECU's CAN side: received frames -> the controller's sensor sample; its output -> frames.
 *
 * Per received frame, mrs_canio_rx_frame() checks E2E (e2e.h) and keeps the
 * decoded values of usable frames. SENSOR comes every period with what the
 * control law uses; once a period mrs_canio_sample() gives the controller its
 * mrs_sensors_t: fresh (sample_age 0) when a usable SENSOR arrived this
 * period, otherwise the last values with their age counted up, so the
 * supervisor goes to fail-safe after its stale limit. FORCE comes at the
 * slower monitor rate with the plausibility-only readings: a usable one
 * leaves them in `monitor` for mrs_controller_monitor() (ecu.c does that as
 * the frame arrives); their timeout is the supervisor's monitor_limit.
 * Frame integers become firmware formats with the generated conversions
 * (mrs_frames.h: mrs_mul_coef by the signal's coefficient, without the
 * saturation tests its raw range cannot reach).
 */
#ifndef MRS_CANIO_H
#define MRS_CANIO_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/controller.h"
#include "mrs/e2e.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    mrs_e2e_rx_t rx_sensor;     /**< E2E receiver of SENSOR */
    mrs_e2e_rx_t rx_force;      /**< E2E receiver of FORCE */
    mrs_sensors_t last;         /**< last SENSOR values (firmware formats), with the age of the last sample */
    mrs_monitor_t monitor;      /**< last usable FORCE values (firmware formats) */
    bool fresh_sensor;          /**< a usable SENSOR arrived this period */
    bool seen_sensor;           /**< any SENSOR arrived this period */
    bool have_sensor;           /**< any usable SENSOR so far */
    uint16_t age;               /**< periods since the last fresh sample */
    uint8_t ctr_current;        /**< alive counter of CURRENT */
    uint8_t ctr_status;         /**< alive counter of STATUS */
    mrs_e2e_status_t st_sensor; /**< last outcome of SENSOR (NO_NEW_DATA in a period without one) */
    mrs_e2e_status_t st_force;  /**< outcome of the last FORCE frame (NO_NEW_DATA before the first) */
} mrs_canio_t;

void mrs_canio_init(mrs_canio_t *io, uint8_t max_delta);

/** One received frame (any id; other ids are ignored and give MRS_E2E_NO_NEW_DATA). A usable FORCE
 * frame's readings are in io->monitor on return (mrs_e2e_usable()). */
mrs_e2e_status_t mrs_canio_rx_frame(mrs_canio_t *io, uint32_t id, const uint8_t data[8]);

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

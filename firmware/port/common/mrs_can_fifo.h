/**
 * @file mrs_can_fifo.h
 * @brief A software FIFO of CAN frames for ports without a CAN controller (the host port, the QEMU boards):
 * a frame that finds it full is lost, as on a real controller.
 */
#ifndef MRS_CAN_FIFO_H
#define MRS_CAN_FIFO_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/can_frame.h"

#define MRS_CAN_FIFO_DEPTH 8u /**< frames a FIFO holds: the C tests deliver up to 8 a period */

typedef struct {
    mrs_can_frame_t f[MRS_CAN_FIFO_DEPTH];
    uint32_t head; /**< next to take */
    uint32_t n;    /**< frames held */
} mrs_can_fifo_t;

/** Put a frame in; false if the FIFO is full (the frame is lost). */
static inline bool mrs_can_fifo_put(mrs_can_fifo_t *q, const mrs_can_frame_t *f)
{
    if (q->n >= MRS_CAN_FIFO_DEPTH) {
        return false;
    }
    q->f[(q->head + q->n) % MRS_CAN_FIFO_DEPTH] = *f;
    q->n++;
    return true;
}

/** Take the oldest frame; false if none is held. */
static inline bool mrs_can_fifo_get(mrs_can_fifo_t *q, mrs_can_frame_t *f)
{
    if (q->n == 0u) {
        return false;
    }
    *f = q->f[q->head];
    q->head = (q->head + 1u) % MRS_CAN_FIFO_DEPTH;
    q->n--;
    return true;
}

#endif /* MRS_CAN_FIFO_H */

/**
 * @file mrs_hal_can_inputs.c
 * @brief hal.h's two input reads for a board whose ECU takes its inputs from CAN frames only.
 *
 * The SENSOR frame carries the sample and the FORCE frame the plausibility reading (canio.h, decoded by the
 * ECU in mrs_ecu_rx): the board has no direct source of either, so both reads report none. A board with
 * the sensors wired to it writes its own (port/template/hal_template.c).
 */
#include "mrs/hal.h"

bool mrs_hal_read_sensors(mrs_sensors_t *s)
{
    (void)s; /* the samples arrive as CAN frames (canio.h) */
    return false;
}

bool mrs_hal_read_monitor(mrs_monitor_t *m)
{
    (void)m; /* the readings arrive in the FORCE frame (canio.h) */
    return false;
}

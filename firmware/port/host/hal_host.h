/**
 * @file hal_host.h
 * @brief Host port of hal.h: sensors, current and CAN in memory, for tests and simulation.
 */
#ifndef MRS_HAL_HOST_H
#define MRS_HAL_HOST_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/hal.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Offer one sensor sample; the next mrs_hal_read_sensors() returns it. */
/** The host port's assertion handler (assert.h): print the location to stderr and abort(); mrs_hal_init
 * installs it. */
void mrs_host_assert_abort(const char *file, uint32_t line);

void mrs_host_put_sensors(const mrs_sensors_t *s);
/** Offer monitor readings; the next mrs_hal_read_monitor() returns them. */
void mrs_host_put_monitor(const mrs_monitor_t *m);
/** The last current written through mrs_hal_set_current(), Q15.16 A. */
int32_t mrs_host_current(void);
/** Number of mrs_hal_set_current() calls since mrs_hal_init(). */
uint32_t mrs_host_current_writes(void);
/** Offer a received CAN frame (an 8-deep FIFO, like a controller's; false if full: the frame is lost). */
bool mrs_host_put_can(const mrs_can_frame_t *f);
/** The oldest transmitted CAN frame not yet taken (an 8-deep FIFO); false if none. */
bool mrs_host_take_can(mrs_can_frame_t *f);
/** mrs_hal_watchdog_kick() calls since mrs_hal_init(). */
uint32_t mrs_host_watchdog_kicks(void);
/** The state the next mrs_hal_can_state() reports (MRS_BUS_ACTIVE after mrs_hal_init()). */
void mrs_host_set_bus_state(mrs_bus_state_t state);

#ifdef __cplusplus
}
#endif

#endif /* MRS_HAL_HOST_H */

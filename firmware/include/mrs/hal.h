/**
 * @file hal.h
 * @brief The hardware boundary: everything a board port provides, one line each.
 *
 * The core (firmware/src/) never includes a vendor header; it reaches the
 * hardware only through these functions, which a port in firmware/port/<name>/
 * implements. firmware/port/host/ implements them in memory for tests;
 * firmware/port/template/ is a compilable starting point for a real MCU, and
 * firmware/port/stm32g4/ is the port for the STM32G474 (docs/porting.md).
 *
 * mrs_hal_init must install the port's assertion handler (mrs_assert_set_handler,
 * assert.h): the coil at 0 A, then a reset; without one a failed assertion stops in
 * a loop until the watchdog resets the part.
 */
#ifndef MRS_HAL_H
#define MRS_HAL_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/can_frame.h"
#include "mrs/signals.h"

#ifdef __cplusplus
extern "C" {
#endif

/** The CAN controller's fault confinement state (ISO 11898-1), as mrs_hal_can_state() reports it. */
typedef enum {
    MRS_BUS_ACTIVE = 0,  /**< error active: both error counters below 96 */
    MRS_BUS_WARNING = 1, /**< an error counter at 96 or more: still error active */
    MRS_BUS_PASSIVE = 2, /**< error passive: an error counter above 127 */
    MRS_BUS_OFF = 3      /**< bus-off: the transmit counter passed 255; the port starts the recovery */
} mrs_bus_state_t;

void mrs_hal_init(void);                        /**< Bring up clocks, sensors, CAN and the current driver (once). */
bool mrs_hal_read_sensors(mrs_sensors_t *s);    /**< The newest sensor sample; false if none arrived since the last call. */
bool mrs_hal_read_monitor(mrs_monitor_t *m);    /**< The newest force reading; false if none since the last call. */
void mrs_hal_set_current(int32_t current_q16);  /**< Command the coil-current driver, Q15.16 A (already in [0, I_max]). */
void mrs_hal_start_tick(uint32_t period_us);    /**< Start the control-rate timer; its handler calls mrs_app_tick(). */
bool mrs_hal_can_receive(mrs_can_frame_t *f);   /**< Take the next received CAN frame; false if none is waiting. */
bool mrs_hal_can_transmit(const mrs_can_frame_t *f); /**< Queue a CAN frame; false if no mailbox is free. */
uint32_t mrs_hal_cycles(void);                  /**< A free-running cycle counter for timing (0 where there is none). */
uint32_t mrs_hal_irq_save(void);                /**< Mask interrupts; returns what mrs_hal_irq_restore() puts back. */
void mrs_hal_irq_restore(uint32_t saved);       /**< Restore the interrupt mask mrs_hal_irq_save() returned. */
void mrs_hal_watchdog_kick(void);               /**< Reload the watchdog: mrs_ecu_service() calls it once a completed period. */
mrs_bus_state_t mrs_hal_can_state(void);        /**< The CAN controller's state; at bus-off the port has started the recovery. */

#ifdef __cplusplus
}
#endif

#endif /* MRS_HAL_H */

/**
 * @file service.h
 * @brief One control period of the ECU through the HAL: what a board's control-tick interrupt calls.
 *
 *     static mrs_ecu_t ecu;
 *     static mrs_service_t service;
 *     // at start-up: mrs_hal_init(); mrs_ecu_init(&ecu, &mrs_ecu_config_default); mrs_hal_start_tick(period_us);
 *     void TIM6_DAC_IRQHandler(void) { ...clear the timer flag...; (void)mrs_ecu_service(&ecu, &service); }
 *
 * The period, in this order, the same on every board, in the HIL's ECU node (src/mrseat/hil/nodes.py) and in the
 * offline frames path (mrseat.controllers.c_chain), which drive the host build through cffi:
 *  1. every frame the CAN controller received since the last period (at most MRS_SERVICE_RX_MAX) goes to
 *     mrs_ecu_rx(), in the order it arrived: the FORCE frame the plant sent after the last CURRENT, then
 *     this period's SENSOR;
 *  2. mrs_ecu_period(): the sample, the supervisor, the law, the limiter, the inverse, the CURRENT frame;
 *  3. the current to the driver (mrs_hal_set_current), then the CURRENT frame to the bus;
 *  4. the CAN controller's state (mrs_hal_can_state) into the period's faults (MRS_FAULT_BUS_*);
 *  5. when due (every status_every periods) the STATUS frame, its faults with every MRS_FAULT_BUS_* seen
 *     since the last STATUS (a bus-off between two STATUS frames is reported by the next);
 *  6. the watchdog kicked, only if the period completed (a step that failed leaves it to bite).
 * A step that fails (a bug, or a configuration refused at run time) commands 0 A and sends no CURRENT
 * frame: the damper driver's command timeout takes it to its own safe state as well.
 */
#ifndef MRS_SERVICE_H
#define MRS_SERVICE_H

#include <stdint.h>

#include "mrs/ecu.h"
#include "mrs/hal.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Frames taken a period at most: the C tests' 8, more than the 2 a period brings (FORCE, SENSOR); what is
 * left waits for the next period (a controller's FIFO overflows first and counts the loss). */
#define MRS_SERVICE_RX_MAX 8u

/** What the periods served so far did (for a debugger, the board's diagnostics and the tests). */
typedef struct {
    uint32_t periods;     /**< periods served */
    uint32_t failed;      /**< periods whose step failed (0 A, no CURRENT, no watchdog kick) */
    uint32_t rx_frames;   /**< frames taken from the CAN controller */
    uint32_t tx_refused;  /**< frames the CAN controller had no room for (lost) */
    mrs_bus_state_t bus;  /**< the CAN controller's state at the last period */
    uint16_t bus_faults;  /**< MRS_FAULT_BUS_* seen since the last STATUS frame went out */
} mrs_service_t;

/** One period (the order above); the step's status. */
mrs_status_t mrs_ecu_service(mrs_ecu_t *e, mrs_service_t *sv);

#ifdef __cplusplus
}
#endif

#endif /* MRS_SERVICE_H */

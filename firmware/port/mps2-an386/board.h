/**
 * @file board.h
 * @brief What the QEMU board port adds to hal.h: its clock, and the CAN mailboxes a test fills and drains.
 *
 * Neither emulated board (mps2-an386, microbit) has a CAN controller, so the
 * port's "CAN controller" is a pair of software FIFOs (port/common/mrs_can_fifo.h): mrs_board_can_inject()
 * puts a frame where mrs_hal_can_receive() finds it, and frames given to
 * mrs_hal_can_transmit() wait in mrs_board_can_take(). A real port (see
 * firmware/port/template/) replaces both with the MCU's CAN peripheral.
 */
#ifndef MRS_BOARD_H
#define MRS_BOARD_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/hal.h"

#ifndef MRS_BOARD_CPU_HZ
#define MRS_BOARD_CPU_HZ 25000000u /**< processor clock, Hz: 25 MHz on mps2-an386 (CMake sets 16 MHz for microbit) */
#endif

/** Put a frame into the receive FIFO; false if it is full (the frame is lost, as on a real controller). */
bool mrs_board_can_inject(const mrs_can_frame_t *f);

/** Take the oldest transmitted frame; false if none is waiting. */
bool mrs_board_can_take(mrs_can_frame_t *f);

/** The last coil-current reference written by mrs_hal_set_current, Q15.16 A. */
int32_t mrs_board_current(void);

/** mrs_hal_watchdog_kick() calls since mrs_hal_init() (the emulated boards have no watchdog). */
uint32_t mrs_board_watchdog_kicks(void);

/** Called from the SysTick handler at the rate mrs_hal_start_tick set; the application defines it. */
void mrs_board_on_tick(void);

#endif /* MRS_BOARD_H */

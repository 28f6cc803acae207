/**
 * @file board.h
 * @brief The STM32G474 board port's constants: clock tree, CAN bit timing, the current driver's input, the
 * watchdog's timeout. Change them here for another board with the same part (docs/porting.md).
 */
#ifndef MRS_STM32G4_BOARD_H
#define MRS_STM32G4_BOARD_H

#include <stdint.h>

/* Clock tree: HSE crystal -> PLL (M, N, R) -> SYSCLK = HCLK = PCLK1 = 170 MHz, range 1 boost mode. */
#define MRS_BOARD_HSE_HZ 24000000u  /**< the board's crystal (24 MHz on a NUCLEO-G474RE, X3) */
#define MRS_BOARD_PLL_M 6u          /**< 24 MHz / 6 = 4 MHz PLL input (2.66-8 MHz allowed) */
#define MRS_BOARD_PLL_N 85u         /**< 4 MHz x 85 = 340 MHz VCO (96-344 MHz allowed) */
#define MRS_BOARD_PLL_R 2u          /**< 340 MHz / 2 = 170 MHz */
#define MRS_BOARD_CPU_HZ ((MRS_BOARD_HSE_HZ / MRS_BOARD_PLL_M) * MRS_BOARD_PLL_N / MRS_BOARD_PLL_R)
#define MRS_BOARD_FLASH_WS 4u       /**< flash wait states at 170 MHz in range 1 boost mode (RM0440 table 9) */

/* FDCAN1 in classic CAN at 1 Mbit/s from PCLK1 (170 MHz): 170 MHz / 5 = 34 MHz, 34 time quanta a bit:
 * sync 1 + tseg1 26 + tseg2 7, sample point 27/34 = 79.4 % (CiA 601-3 asks 75-90 %; 80 % at 1 Mbit/s is
 * usual), SJW 7 (the largest tseg2 allows). 1 Mbit/s: 2 kHz periods need 57 % of 500 kbit/s already at 1 kHz
 * (docs/hil.md), so the full classic rate. The crystal, not the HSI16 (1 %), keeps the clock within CAN's
 * oscillator tolerance. */
#define MRS_BOARD_CAN_BITRATE 1000000u
#define MRS_BOARD_CAN_PRESCALER 5u
#define MRS_BOARD_CAN_TSEG1 26u
#define MRS_BOARD_CAN_TSEG2 7u
#define MRS_BOARD_CAN_SJW 7u

/* The current driver takes its reference from DAC1 channel 1 (PA4): 0-4095 for 0 A to this full scale. */
#define MRS_BOARD_DAC_FULL_SCALE_Q16 ((int32_t)2 << 16) /**< 2 A at code 4095 (the driver's input range) */

/* The independent watchdog: LSI 32 kHz / 4 = 8 kHz, 16 counts = 2 ms, four 500 us periods: a stuck tick or
 * a period that never ends resets the part within 2 ms, and the driver's own command timeout has already
 * taken the coil to its safe current by then. */
#define MRS_BOARD_IWDG_PR 0u        /**< prescaler /4 */
#define MRS_BOARD_IWDG_RELOAD 15u   /**< (15 + 1) counts of 125 us = 2 ms */

#define MRS_BOARD_TICK_PRIORITY 0x40u /**< TIM6's NVIC priority (upper 4 bits used: level 4) */

/** The stack's size, bytes (the linker script reserves it; tools/stm32_bounds.py checks the worst call chain). */
#define MRS_BOARD_STACK_BYTES 2048u

#if (MRS_BOARD_CPU_HZ / MRS_BOARD_CAN_PRESCALER / (1u + MRS_BOARD_CAN_TSEG1 + MRS_BOARD_CAN_TSEG2)) != MRS_BOARD_CAN_BITRATE
#error "the CAN bit timing does not give MRS_BOARD_CAN_BITRATE from MRS_BOARD_CPU_HZ"
#endif
#if MRS_BOARD_CPU_HZ != 170000000u
#error "the flash wait states and the timer prescaler are set for 170 MHz"
#endif

#include "mrs/service.h"
#include "mrs/signals.h"

/** What the periods did (main.c; the PIL emulator and a debugger read it: mrseat.fw.pil). */
extern mrs_service_t mrs_board_service;
/** Where the ECU's output is (mrs_output_t: current, forces, faults, state), for the emulator and a debugger. */
extern const mrs_output_t *const mrs_board_out;
/** Non-zero when the last reset was the independent watchdog's (RCC_CSR.IWDGRSTF, read at start-up). */
extern uint32_t mrs_board_watchdog_reset;
/** TIM6's interrupt handler (the vector table's entry 16 + 54). */
void TIM6_DAC_IRQHandler(void);

/** Called by TIM6's interrupt at the control rate (main.c). */
void mrs_board_on_tick(void);

#endif /* MRS_STM32G4_BOARD_H */

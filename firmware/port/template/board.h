/**
 * @file board.h
 * @brief Template board: the constants a port sets (docs/porting.md); these are placeholders.
 */
#ifndef MRS_TEMPLATE_BOARD_H
#define MRS_TEMPLATE_BOARD_H

#define MRS_BOARD_CPU_HZ 16000000u /**< the core clock after mrs_hal_init [Hz] */
#define MRS_BOARD_TICK_IRQN 0u     /**< the control timer's interrupt number (its vector in startup.c) */

/** Called by the control timer's interrupt at the control rate (main.c). */
void mrs_board_on_tick(void);

#endif /* MRS_TEMPLATE_BOARD_H */

/**
 * @file mrs_startup.h
 * @brief What a Cortex-M board's startup.c shares with its linker script: the symbols of the sections the
 * reset handler copies (.data, from its image in flash) and zeroes (.bss), the stack's top, the reset
 * handler and the type of a vector table entry.
 */
#ifndef MRS_STARTUP_H
#define MRS_STARTUP_H

#include <stdint.h>

extern uint32_t __data_load[];  /**< linker script: .data's image in flash */
extern uint32_t __data_start[]; /**< linker script: .data in RAM */
extern uint32_t __data_end[];
extern uint32_t __bss_start[];
extern uint32_t __bss_end[];
extern uint32_t __stack_top[]; /**< the initial stack pointer, the vector table's first entry */

/** Copies .data, zeroes .bss (and what else the board's memory needs), calls main(); never returns. */
void Reset_Handler(void) __attribute__((noreturn));

/** An entry of the vector table: a handler's address (the first entry is the stack's top, cast). */
typedef void (*mrs_vector_t)(void);

#endif /* MRS_STARTUP_H */

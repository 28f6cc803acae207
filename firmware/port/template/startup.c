/**
 * @file startup.c
 * @brief Template reset and vector table for a Cortex-M part: fill in the part's interrupt count and the
 * control timer's vector (board.h), and what a fault does (0 A at the driver, then a reset).
 */
#include <stdint.h>

#include "mrs_startup.h" /* template.ld's section symbols, Reset_Handler, mrs_vector_t */

int main(void);
void Fault_Handler(void) __attribute__((noreturn));
void Tick_IRQHandler(void);

void Reset_Handler(void)
{
    const uint32_t *src = __data_load;
    uint32_t *dst = __data_start;
    while (dst < __data_end) {
        *dst = *src;
        dst++;
        src++;
    }
    dst = __bss_start;
    while (dst < __bss_end) {
        *dst = 0u;
        dst++;
    }
    (void)main();
    Fault_Handler();
}

/* The part's driver reference to 0 A here, then a system reset (SCB->AIRCR = 0x05FA0004). */
void Fault_Handler(void)
{
    for (;;) {
    }
}

extern const mrs_vector_t mrs_vectors[17];
__attribute__((section(".isr_vector"), used)) const mrs_vector_t mrs_vectors[17] = {
    (mrs_vector_t)(uintptr_t)__stack_top, Reset_Handler, Fault_Handler, Fault_Handler, Fault_Handler,
    Fault_Handler, Fault_Handler, 0, 0, 0, 0, Fault_Handler, Fault_Handler, 0, Fault_Handler, Fault_Handler,
    Tick_IRQHandler, /* IRQ 0 here: put the control timer's vector at 16 + MRS_BOARD_TICK_IRQN */
};

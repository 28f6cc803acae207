/**
 * @file startup.c
 * @brief Reset and the vector table of the STM32G474 (16 Cortex-M4 exceptions, 102 interrupts, RM0440 table 97).
 *
 * Reset copies .data and the control step's code (.text.mrs, run from CCM SRAM) from flash, zeroes .bss and
 * calls main(). Every fault and every interrupt this port does not use lands in Fault_Handler: the coil's
 * reference to 0 A and a system reset (the watchdog would reset the part a little later anyway).
 */
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "mrs_startup.h"
#include "regs.h"

extern uint32_t __mrs_text_load[]; /* stm32g474.ld: the control step's code, from flash into CCM SRAM */
extern uint32_t __mrs_text_start[];
extern uint32_t __mrs_text_end[];

int main(void);
void Fault_Handler(void) __attribute__((noreturn));

#define MRS_N_IRQS 102u
#define MRS_N_VECTORS (16u + MRS_N_IRQS)

static void copy_words(uint32_t *to, const uint32_t *from, const uint32_t *end)
{
    uint32_t *dst = to;
    const uint32_t *src = from;
    while (dst < end) {
        *dst = *src;
        dst++;
        src++;
    }
}

void Reset_Handler(void)
{
    copy_words(__data_start, __data_load, __data_end);
    copy_words(__mrs_text_start, __mrs_text_load, __mrs_text_end);
    uint32_t *p = __bss_start;
    while (p < __bss_end) {
        *p = 0u;
        p++;
    }
    __asm__ volatile("dsb\n\tisb" ::: "memory"); /* the copied code is visible to the fetches that follow */
    (void)main();
    Fault_Handler(); /* main never returns */
}

void Fault_Handler(void)
{
    DAC1_DHR12R1 = 0u; /* the current driver's reference: 0 A */
    SCB_AIRCR = SCB_AIRCR_RESET;
    for (;;) {
    }
}

/* The table: SP, reset, the system exceptions, then the interrupts, TIM6_DAC (54) the only one used. */
#define V_FAULT Fault_Handler
#define V_ROW8 V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT
extern const mrs_vector_t mrs_vectors[MRS_N_VECTORS];
__attribute__((section(".isr_vector"), used)) const mrs_vector_t mrs_vectors[MRS_N_VECTORS] = {
    (mrs_vector_t)(uintptr_t)__stack_top, Reset_Handler,
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT,           /* NMI, HardFault, MemManage, BusFault, UsageFault */
    NULL, NULL, NULL, NULL,
    V_FAULT, V_FAULT, NULL, V_FAULT, V_FAULT,              /* SVCall, DebugMon, -, PendSV, SysTick */
    V_ROW8, V_ROW8, V_ROW8, V_ROW8, V_ROW8, V_ROW8,        /* IRQ 0-47 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* IRQ 48-53 */
    TIM6_DAC_IRQHandler,                                  /* IRQ 54: TIM6 and DAC1/3 underrun */
    V_FAULT,                                              /* IRQ 55 */
    V_ROW8, V_ROW8, V_ROW8, V_ROW8, V_ROW8,               /* IRQ 56-95 */
    V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, V_FAULT, /* IRQ 96-101 */
};

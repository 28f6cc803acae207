/**
 * @file mrs_cortexm.h
 * @brief What every Cortex-M port does alike (ARMv6-M and ARMv7-M): the interrupt mask (PRIMASK) behind
 * mrs_hal_irq_save() / mrs_hal_irq_restore().
 */
#ifndef MRS_CORTEXM_H
#define MRS_CORTEXM_H

#include <stdint.h>

/** Mask interrupts (CPSID I); the PRIMASK before, for mrs_cortexm_irq_restore(). */
static inline uint32_t mrs_cortexm_irq_save(void)
{
    uint32_t primask;
    __asm__ volatile("mrs %0, primask\n\tcpsid i" : "=r"(primask)::"memory");
    return primask;
}

/** Put back the PRIMASK mrs_cortexm_irq_save() returned. */
static inline void mrs_cortexm_irq_restore(uint32_t saved)
{
    __asm__ volatile("msr primask, %0" ::"r"(saved) : "memory");
}

#endif /* MRS_CORTEXM_H */

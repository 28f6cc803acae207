/**
 * @file hal_mps2.c
 * @brief hal.h for the QEMU Cortex-M boards: SysTick control timer, software CAN FIFOs, current register.
 *
 * Sensor input reaches this ECU over CAN (SENSOR and FORCE frames, canio.h),
 * so the input reads are the common ones that report none (port/common/mrs_hal_can_inputs.c). The current
 * driver is a variable standing for the PWM reference register. The timer is
 * the Cortex-M SysTick, clocked by the processor clock (MRS_BOARD_CPU_HZ).
 */
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "mrs/assert.h"
#include "mrs/hal.h"
#include "mrs_can_fifo.h"
#include "mrs_cortexm.h"
#include "semihost.h"

/* SysTick (ARMv6-M and ARMv7-M System Control Space) */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)
#define SYST_CSR_ENABLE 0x1u
#define SYST_CSR_TICKINT 0x2u
#define SYST_CSR_CLKSOURCE 0x4u
#define SYST_RVR_MAX 0x00FFFFFFu

static mrs_can_fifo_t g_board_rx;
static mrs_can_fifo_t g_board_tx;
static volatile int32_t g_current_ref; /* the driver's reference register, Q15.16 A */
static volatile uint32_t g_ticks;      /* SysTick periods since mrs_hal_start_tick */
static uint32_t g_reload;              /* SysTick reload + 1, processor cycles per period */
static uint32_t g_kicks;               /* mrs_hal_watchdog_kick calls */

/* A failed assertion (assert.h) on the board: the coil at 0 A, the location on the console, and the
 * emulation ends with a failure status (a real board would reset through its watchdog). */
static void board_assert(const char *file, uint32_t line)
{
    g_current_ref = 0;
    mrs_sh_write0("mrs: assertion failed at ");
    mrs_sh_write0(file);
    mrs_sh_write0("\n");
    (void)line;
    mrs_sh_exit(3);
}

void mrs_hal_init(void)
{
    mrs_assert_set_handler(board_assert);
    SYST_CSR = 0u;
    g_board_rx.head = 0u;
    g_board_rx.n = 0u;
    g_board_tx.head = 0u;
    g_board_tx.n = 0u;
    g_current_ref = 0;
    g_ticks = 0u;
    g_kicks = 0u;
}

void mrs_hal_set_current(int32_t current_q16)
{
    g_current_ref = current_q16;
}

void mrs_hal_start_tick(uint32_t period_us)
{
    uint32_t cycles = (MRS_BOARD_CPU_HZ / 1000000u) * period_us;
    if ((cycles == 0u) || (cycles > (SYST_RVR_MAX + 1u))) {
        cycles = SYST_RVR_MAX + 1u;
    }
    g_reload = cycles;
    SYST_RVR = cycles - 1u;
    SYST_CVR = 0u;
    SYST_CSR = SYST_CSR_ENABLE | SYST_CSR_TICKINT | SYST_CSR_CLKSOURCE;
}

bool mrs_hal_can_receive(mrs_can_frame_t *f)
{
    return mrs_can_fifo_get(&g_board_rx, f);
}

bool mrs_hal_can_transmit(const mrs_can_frame_t *f)
{
    return mrs_can_fifo_put(&g_board_tx, f);
}

uint32_t mrs_hal_cycles(void)
{
    /* SysTick counts down from the reload value within each period */
    return (g_ticks * g_reload) + (g_reload - 1u - SYST_CVR);
}

uint32_t mrs_hal_irq_save(void)
{
    return mrs_cortexm_irq_save();
}

void mrs_hal_irq_restore(uint32_t saved)
{
    mrs_cortexm_irq_restore(saved);
}

void mrs_hal_watchdog_kick(void)
{
    g_kicks++; /* the emulated boards have no watchdog: the count is the image's report */
}

mrs_bus_state_t mrs_hal_can_state(void)
{
    return MRS_BUS_ACTIVE; /* software FIFOs: no bus, no errors */
}

uint32_t mrs_board_watchdog_kicks(void)
{
    return g_kicks;
}

bool mrs_board_can_inject(const mrs_can_frame_t *f)
{
    return mrs_can_fifo_put(&g_board_rx, f);
}

bool mrs_board_can_take(mrs_can_frame_t *f)
{
    return mrs_can_fifo_get(&g_board_tx, f);
}

int32_t mrs_board_current(void)
{
    return g_current_ref;
}

void SysTick_Handler(void);
void SysTick_Handler(void)
{
    g_ticks++;
    mrs_board_on_tick();
}

/**
 * @file main.c
 * @brief The STM32G474 image: the ECU served from TIM6's interrupt at the control rate.
 *
 * main() brings up the part (mrs_hal_init: 0 A, clocks, FDCAN1, DWT), initialises the ECU with the generated
 * configuration, then starts the control tick and the watchdog (mrs_hal_start_tick) and sleeps. Each TIM6
 * interrupt is one period, mrs_ecu_service() (service.h). A configuration the ECU refuses leaves the coil at
 * 0 A and the tick stopped: the watchdog is never started, the driver's command timeout keeps 0 A.
 * Whether the last reset was the independent watchdog's is kept in mrs_board_watchdog_reset (for a
 * debugger and the emulator); STATUS has no field for it: after any reset the supervisor starts from INIT.
 */
#include <stddef.h>
#include <stdint.h>

#include "board.h"
#include "mrs/ecu.h"
#include "mrs/hal.h"
#include "mrs/service.h"
#include "mrs_config_default.h"
#include "regs.h"

static mrs_ecu_t g_ecu;

/* read through the symbol table only (the emulator, a debugger): kept, under their names, by the link-time
 * optimisation, which would otherwise drop or rename what no C reads */
#define MRS_BOARD_VISIBLE __attribute__((used, externally_visible))
MRS_BOARD_VISIBLE mrs_service_t mrs_board_service;
MRS_BOARD_VISIBLE const mrs_output_t *const mrs_board_out = &g_ecu.out;
MRS_BOARD_VISIBLE uint32_t mrs_board_watchdog_reset;

void TIM6_DAC_IRQHandler(void)
{
    TIM6_SR = 0u; /* clear UIF first: a period that overruns shows as the next interrupt pending */
    mrs_board_on_tick();
}

void mrs_board_on_tick(void)
{
    (void)mrs_ecu_service(&g_ecu, &mrs_board_service);
}

int main(void)
{
    mrs_board_watchdog_reset = RCC_CSR & RCC_CSR_IWDGRSTF;
    RCC_CSR |= RCC_CSR_RMVF;
    mrs_hal_init();
    if (mrs_ecu_init(&g_ecu, &mrs_ecu_config_default) == MRS_OK) {
        mrs_hal_start_tick(MRS_CONFIG_DEFAULT_PERIOD_US);
    }
    for (;;) {
        __asm__ volatile("wfi");
    }
}

/**
 * @file main.c
 * @brief Template image: bring-up, the ECU, and one mrs_ecu_service() period per control tick.
 */
#include "board.h"
#include "mrs/ecu.h"
#include "mrs/hal.h"
#include "mrs/service.h"
#include "mrs_config_default.h"

static mrs_ecu_t g_ecu;
static mrs_service_t g_service;

/* The control timer's interrupt: clear its flag here, then the period. */
void Tick_IRQHandler(void);
void Tick_IRQHandler(void)
{
    mrs_board_on_tick();
}

void mrs_board_on_tick(void)
{
    (void)mrs_ecu_service(&g_ecu, &g_service);
}

int main(void)
{
    mrs_hal_init(); /* 0 A first, clocks, CAN, the assertion handler */
    if (mrs_ecu_init(&g_ecu, &mrs_ecu_config_default) == MRS_OK) {
        mrs_hal_start_tick(MRS_CONFIG_DEFAULT_PERIOD_US); /* and the watchdog */
    }
    for (;;) {
        __asm__ volatile("wfi");
    }
}

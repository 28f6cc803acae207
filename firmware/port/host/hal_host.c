/**
 * @file hal_host.c
 * @brief Host port of hal.h, in memory (not thread-safe; one controller per process).
 */
#include "hal_host.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "mrs/assert.h"
#include "mrs_can_fifo.h"

static mrs_sensors_t g_sensors;
static bool g_sensors_new;
static mrs_monitor_t g_monitor;
static bool g_monitor_new;
static int32_t g_current;
static uint32_t g_writes;
static mrs_can_fifo_t g_rx;
static mrs_can_fifo_t g_tx;
static uint32_t g_cycles;
static uint32_t g_kicks;
static uint32_t g_irq_masked;
static mrs_bus_state_t g_bus;

void mrs_host_assert_abort(const char *file, uint32_t line)
{
    (void)fprintf(stderr, "mrs: assertion failed at %s:%lu (a firmware bug)\n", file, (unsigned long)line);
    abort();
}

void mrs_hal_init(void)
{
    mrs_assert_set_handler(mrs_host_assert_abort);
    (void)memset(&g_sensors, 0, sizeof g_sensors);
    g_sensors_new = false;
    (void)memset(&g_monitor, 0, sizeof g_monitor);
    g_monitor_new = false;
    g_current = 0;
    g_writes = 0u;
    (void)memset(&g_rx, 0, sizeof g_rx);
    (void)memset(&g_tx, 0, sizeof g_tx);
    g_cycles = 0u;
    g_kicks = 0u;
    g_irq_masked = 0u;
    g_bus = MRS_BUS_ACTIVE;
}

bool mrs_hal_read_sensors(mrs_sensors_t *s)
{
    if (!g_sensors_new) {
        return false;
    }
    *s = g_sensors;
    g_sensors_new = false;
    return true;
}

bool mrs_hal_read_monitor(mrs_monitor_t *m)
{
    if (!g_monitor_new) {
        return false;
    }
    *m = g_monitor;
    g_monitor_new = false;
    return true;
}

void mrs_hal_set_current(int32_t current_q16)
{
    g_current = current_q16;
    g_writes++;
}

void mrs_hal_start_tick(uint32_t period_us)
{
    (void)period_us; /* the host calls mrs_app_tick() itself, in simulated time */
}

bool mrs_hal_can_receive(mrs_can_frame_t *f)
{
    return mrs_can_fifo_get(&g_rx, f);
}

bool mrs_hal_can_transmit(const mrs_can_frame_t *f)
{
    return mrs_can_fifo_put(&g_tx, f);
}

uint32_t mrs_hal_irq_save(void)
{
    const uint32_t was = g_irq_masked;
    g_irq_masked = 1u;
    return was;
}

void mrs_hal_irq_restore(uint32_t saved)
{
    g_irq_masked = saved;
}

void mrs_hal_watchdog_kick(void)
{
    g_kicks++;
}

mrs_bus_state_t mrs_hal_can_state(void)
{
    return g_bus;
}

uint32_t mrs_hal_cycles(void)
{
    return ++g_cycles;
}

void mrs_host_put_sensors(const mrs_sensors_t *s)
{
    g_sensors = *s;
    g_sensors_new = true;
}

void mrs_host_put_monitor(const mrs_monitor_t *m)
{
    g_monitor = *m;
    g_monitor_new = true;
}

int32_t mrs_host_current(void)
{
    return g_current;
}

uint32_t mrs_host_current_writes(void)
{
    return g_writes;
}

bool mrs_host_put_can(const mrs_can_frame_t *f)
{
    return mrs_can_fifo_put(&g_rx, f);
}

bool mrs_host_take_can(mrs_can_frame_t *f)
{
    return mrs_can_fifo_get(&g_tx, f);
}

uint32_t mrs_host_watchdog_kicks(void)
{
    return g_kicks;
}

void mrs_host_set_bus_state(mrs_bus_state_t state)
{
    g_bus = state;
}

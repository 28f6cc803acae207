/**
 * @file main.c
 * @brief The flashable image of the QEMU board port: the ECU running from SysTick at the control rate.
 *
 *     qemu-system-arm -M mps2-an386 -nographic -nic none -semihosting-config enable=on,target=native \
 *                     -kernel build-m4/firmware/port/mps2-an386/mrseat_mps2.elf
 *
 * SysTick interrupts every MRS_CONFIG_DEFAULT_PERIOD_US (500 us, 2 kHz). Each
 * interrupt is one complete period (ecu.h): the frames received are decoded
 * and E2E-checked, mrs_ecu_period runs the supervisor, ADRC, limiter and
 * inverse, the current goes to the driver and the CURRENT (and every 200th
 * period a STATUS) frame is queued for transmission.
 * The emulated board has no CAN bus and no plant, so the "bus" delivers, at
 * the start of every period, the SENSOR frame of a seat at rest, and every
 * MRS_CONFIG_DEFAULT_MONITOR_EVERY periods its FORCE frame (all values 0,
 * E2E-protected, counters running), FORCE first as on the bus (it follows
 * the last period's CURRENT). After MRS_RUN_PERIODS
 * periods the image prints a summary over semihosting and exits with status
 * 0 if every period ran, every CURRENT frame was queued and the controller
 * is in MRS_STATE_RUN; 1 otherwise. It also reports the stack's high-water
 * mark (the stack is painted before the timer starts), which
 * tools/target_cost.py adds to the static RAM in the README's table. The bit-exact check of the same step
 * against the host build is done by the C test programs (firmware/tests/).
 */
#include <stdbool.h>
#include <stdint.h>
#include <string.h>

#include "board.h"
#include "mrs/e2e.h"
#include "mrs/ecu.h"
#include "mrs/hal.h"
#include "mrs/service.h"
#include "mrs/supervisor.h"
#include "mrs_config_default.h"
#include "mrs_frames.h"
#include "semihost.h"

#ifndef MRS_RUN_PERIODS
#define MRS_RUN_PERIODS 2000u /**< periods the image runs before it reports (1 s at 2 kHz) */
#endif

#define MRS_STACK_PAINT_BYTES 4096u /**< stack bytes painted to find the high-water mark */
#define MRS_STACK_PATTERN 0xA5A5A5A5u

extern uint32_t __stack_top[]; /* linker script */

static mrs_ecu_t g_ecu;
static mrs_service_t g_service;
static volatile uint32_t g_periods;
static uint32_t g_current_frames;
static uint32_t g_status_frames;
static uint32_t g_errors;
static uint8_t g_ctr_sensor;
static uint8_t g_ctr_force;
static uint32_t g_force_countdown; /* periods until the next FORCE frame (0: this one) */

/* The stand-in bus: a seat at rest. */
static void deliver_rest_frames(void)
{
    mrs_can_frame_t f;
    const mrs_frame_sensor_t s = {0u, 0u, 0, 0, 0, 0};
    const mrs_frame_force_t fo = {0u, 0u, 0, 0u, 0u};
    f.dlc = 8u;
    if (g_force_countdown == 0u) { /* the plant sends it after the last period's CURRENT */
        g_force_countdown = MRS_CONFIG_DEFAULT_MONITOR_EVERY;
        f.id = MRS_FRAME_FORCE_ID;
        mrs_frame_force_pack(f.data, &fo);
        mrs_e2e_p01_protect(f.data, 8u, (uint16_t)MRS_FRAME_FORCE_ID, &g_ctr_force);
        g_errors += mrs_board_can_inject(&f) ? 0u : 1u;
    }
    g_force_countdown--;
    f.id = MRS_FRAME_SENSOR_ID;
    mrs_frame_sensor_pack(f.data, &s);
    mrs_e2e_p01_protect(f.data, 8u, (uint16_t)MRS_FRAME_SENSOR_ID, &g_ctr_sensor);
    g_errors += mrs_board_can_inject(&f) ? 0u : 1u;
}

void mrs_board_on_tick(void)
{
    if (g_periods >= MRS_RUN_PERIODS) {
        return;
    }
    deliver_rest_frames();
    if (mrs_ecu_service(&g_ecu, &g_service) != MRS_OK) {
        g_errors++;
    }
    mrs_can_frame_t f;
    while (mrs_board_can_take(&f)) { /* the stand-in bus takes what was sent */
        if (f.id == MRS_FRAME_CURRENT_ID) {
            g_current_frames++;
        } else {
            g_status_frames++;
        }
    }
    g_periods++;
}

/* Paint the unused stack below this function's frame. */
static __attribute__((noinline)) void stack_paint(void)
{
    uint32_t here = 0u;
    uint32_t *p = (uint32_t *)((uintptr_t)__stack_top - MRS_STACK_PAINT_BYTES);
    uint32_t *const stop = (uint32_t *)(((uintptr_t)&here - 64u) & ~(uintptr_t)3u);
    while (p < stop) {
        *p = MRS_STACK_PATTERN;
        p++;
    }
}

/* Bytes of stack ever used, from the top of RAM down to the deepest overwritten word. */
static uint32_t stack_peak(void)
{
    const uint32_t *p = (const uint32_t *)((uintptr_t)__stack_top - MRS_STACK_PAINT_BYTES);
    while ((p < __stack_top) && (*p == MRS_STACK_PATTERN)) {
        p++;
    }
    return (uint32_t)((uintptr_t)__stack_top - (uintptr_t)p);
}

static void put_u32(const char *label, uint32_t value)
{
    uint32_t v = value;
    char buf[48];
    char digits[11];
    size_t n = 0u;
    do {
        digits[n] = "0123456789"[v % 10u];
        n++;
        v /= 10u;
    } while ((v != 0u) && (n < sizeof digits));
    size_t len = strlen(label);
    (void)memcpy(buf, label, len);
    while (n > 0u) {
        n--;
        buf[len] = digits[n];
        len++;
    }
    buf[len] = '\n';
    buf[len + 1u] = '\0';
    mrs_sh_write0(buf);
}

int main(int argc, char **argv)
{
    (void)argc;
    (void)argv;
    mrs_hal_init();
    if (mrs_ecu_init(&g_ecu, &mrs_ecu_config_default) != MRS_OK) {
        mrs_sh_write0("mrseat: the default configuration was refused\n");
        return 1;
    }
    stack_paint();
    mrs_hal_start_tick(MRS_CONFIG_DEFAULT_PERIOD_US);
    while (g_periods < MRS_RUN_PERIODS) {
        __asm__ volatile("wfi");
    }
    mrs_hal_start_tick(0u);
    put_u32("mrseat: periods ", g_periods);
    put_u32("mrseat: current frames ", g_current_frames);
    put_u32("mrseat: status frames ", g_status_frames);
    put_u32("mrseat: frames taken ", g_service.rx_frames);
    put_u32("mrseat: watchdog kicks ", mrs_board_watchdog_kicks());
    put_u32("mrseat: state ", g_ecu.out.state);
    put_u32("mrseat: faults ", g_ecu.out.faults);
    put_u32("mrseat: errors ", g_errors);
    put_u32("mrseat: stack peak bytes ", stack_peak());
    const uint32_t force_due = (MRS_RUN_PERIODS + MRS_CONFIG_DEFAULT_MONITOR_EVERY - 1u) / MRS_CONFIG_DEFAULT_MONITOR_EVERY;
    const bool ok = (g_periods == MRS_RUN_PERIODS) && (g_current_frames == MRS_RUN_PERIODS) && (g_errors == 0u) &&
                    (g_service.rx_frames == MRS_RUN_PERIODS + force_due) && (g_service.tx_refused == 0u) &&
                    (mrs_board_watchdog_kicks() == MRS_RUN_PERIODS) && (g_ecu.out.state == MRS_STATE_RUN) && (g_ecu.out.faults == 0u);
    mrs_sh_write0(ok ? "mrseat: ok\n" : "mrseat: FAILED\n");
    return ok ? 0 : 1;
}

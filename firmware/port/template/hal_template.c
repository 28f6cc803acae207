/**
 * @file hal_template.c
 * @brief Template port: copy to firmware/port/<board>/ and fill in each function for the MCU.
 *
 * It compiles as it is (CI builds it with the firmware flags for Cortex-M4 and
 * M0+) so that a new port starts from code that builds. Each function says
 * what the board must do; the bodies are the safe do-nothing defaults a port
 * replaces. Keep vendor headers inside the port folder.
 */
#include "mrs/assert.h"
#include "mrs/hal.h"

/* A failed assertion (assert.h): the driver's reference to 0 A, then a reset (SCB->AIRCR on Cortex-M);
 * until a port writes those, it waits for the watchdog. */
static void template_assert(const char *file, uint32_t line)
{
    (void)file;
    (void)line;
    for (;;) {
    }
}

/* The coil-current driver's output at 0 A first, then clocks, the sensor ADC or CAN reception, the CAN
 * controller and the cycle counter; install the assertion handler (a port must: hal.h). */
void mrs_hal_init(void)
{
    mrs_assert_set_handler(template_assert);
}

/* Copy the newest sample (from the ADC DMA buffer or the last decoded sensor
 * frame) into *s and return true; return false if no new sample arrived. */
bool mrs_hal_read_sensors(mrs_sensors_t *s)
{
    (void)s;
    return false;
}

/* Copy the newest plausibility-only reading (the load cell; a slower rate is
 * enough, 100 Hz by default) into *m and return true; false if none arrived.
 * The seat accelerometer belongs in mrs_hal_read_sensors: a comfort law uses it. */
bool mrs_hal_read_monitor(mrs_monitor_t *m)
{
    (void)m;
    return false;
}

/* Set the current-driver reference, Q15.16 A (the core has already clamped
 * it to [0, I_max] and slew-limited it). */
void mrs_hal_set_current(int32_t current_q16)
{
    (void)current_q16;
}

/* Start a timer at 1/period_us whose interrupt handler calls mrs_app_tick(). */
void mrs_hal_start_tick(uint32_t period_us)
{
    (void)period_us;
}

/* Pop the next frame from the CAN receive FIFO into *f; false if empty. */
bool mrs_hal_can_receive(mrs_can_frame_t *f)
{
    (void)f;
    return false;
}

/* Put *f into a free transmit mailbox; false if none is free. */
bool mrs_hal_can_transmit(const mrs_can_frame_t *f)
{
    (void)f;
    return false;
}

/* Return a free-running cycle counter (for example DWT->CYCCNT on Cortex-M4; 0 if none). */
uint32_t mrs_hal_cycles(void)
{
    return 0u;
}

/* Mask interrupts (PRIMASK on Cortex-M: MRS then CPSID I) and return the previous mask. */
uint32_t mrs_hal_irq_save(void)
{
    return 0u;
}

/* Put back the mask mrs_hal_irq_save() returned (MSR PRIMASK). */
void mrs_hal_irq_restore(uint32_t saved)
{
    (void)saved;
}

/* Reload the independent watchdog; mrs_ecu_service() calls it once per completed period. Start the
 * watchdog in mrs_hal_init() with a timeout of a few periods, so that a stuck tick or a hang resets the part. */
void mrs_hal_watchdog_kick(void)
{
}

/* The CAN controller's fault confinement state; at bus-off start the recovery the standard allows (128
 * occurrences of 11 recessive bits, then error active again) and report MRS_BUS_OFF until it is done. */
mrs_bus_state_t mrs_hal_can_state(void)
{
    return MRS_BUS_ACTIVE;
}

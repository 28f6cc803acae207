/**
 * @file app.h
 * @brief The control-rate task a port's timer calls: sensors -> controller -> current driver.
 *
 *     static const mrs_controller_cfg_t cfg = { ... };   // generated or designed offline
 *     static mrs_app_t app;
 *     mrs_hal_init();
 *     if (mrs_app_init(&app, &cfg) != MRS_OK) { ... }
 *     mrs_hal_start_tick(500u);                           // 2 kHz; the handler calls mrs_app_tick(&app)
 *
 * Each tick: take the newest sample (mrs_hal_read_sensors); when none came,
 * reuse the last one with its sample_age increased, so the supervisor sees a
 * stale sample; run mrs_controller_sample; write the current at once
 * (mrs_hal_set_current); then hand new force and seat-acceleration readings,
 * if any (mrs_hal_read_monitor), to the supervisor (mrs_controller_monitor),
 * and do the observer's background part.
 */
#ifndef MRS_APP_H
#define MRS_APP_H

#include <stdint.h>

#include "mrs/controller.h"

#ifdef __cplusplus
extern "C" {
#endif

typedef struct {
    mrs_controller_t ctrl; /**< the controller */
    mrs_sensors_t last;    /**< last sample received (its age counts up while none arrives) */
    mrs_output_t out;      /**< last output */
    uint32_t ticks;        /**< ticks run */
} mrs_app_t;

MRS_MUST_CHECK mrs_status_t mrs_app_init(mrs_app_t *a, const mrs_controller_cfg_t *cfg);

/** One control period; call from the timer at the control rate. */
MRS_MUST_CHECK mrs_status_t mrs_app_tick(mrs_app_t *a);

#ifdef __cplusplus
}
#endif

#endif /* MRS_APP_H */

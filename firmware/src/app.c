/**
 * @file app.c
 * @brief The control-rate task; see app.h.
 */
#include "mrs/app.h"

#include <stddef.h>
#include <string.h>

#include "mrs/hal.h"

mrs_status_t mrs_app_init(mrs_app_t *a, const mrs_controller_cfg_t *cfg)
{
    if (a == NULL) {
        return MRS_ERR_NULL;
    }
    (void)memset(a, 0, sizeof *a);
    a->last.sample_age = UINT16_MAX; /* no sample yet: stale */
    return mrs_controller_init(&a->ctrl, cfg);
}

mrs_status_t mrs_app_tick(mrs_app_t *a)
{
    if (a == NULL) {
        return MRS_ERR_NULL;
    }
    mrs_sensors_t s;
    if (mrs_hal_read_sensors(&s)) {
        a->last = s;
    } else {
        a->last.sample_age = (a->last.sample_age < UINT16_MAX) ? (uint16_t)(a->last.sample_age + 1u) : UINT16_MAX;
        a->last.cmd_age = (a->last.cmd_age < UINT16_MAX) ? (uint16_t)(a->last.cmd_age + 1u) : UINT16_MAX;
    }
    mrs_status_t st = mrs_controller_sample(&a->ctrl, &a->last, &a->out);
    if (st != MRS_OK) {
        return st;
    }
    mrs_hal_set_current(a->out.current);
    mrs_monitor_t m;
    if (mrs_hal_read_monitor(&m)) { /* after the current is out: the supervisor holds the outcome */
        st = mrs_controller_monitor(&a->ctrl, &m);
        if (st != MRS_OK) {
            return st;
        }
    }
    st = mrs_controller_background(&a->ctrl);
    a->ticks++;
    return st;
}

/**
 * @file supervisor.c
 * @brief Safety supervisor; see supervisor.h.
 */
#include "mrs/supervisor.h"

#include "mrs/fixed.h"

void mrs_supervisor_reset(mrs_supervisor_t *s, const mrs_supervisor_cfg_t *cfg)
{
    s->faults = 0u;
    s->good = 0u;
    s->state = MRS_STATE_INIT;
    s->have_prev = false;
    s->x_prev = 0;
    s->i_out = mrs_clamp_s32(cfg->i_failsafe, 0, cfg->i_max);
    s->mon_flags = 0u;
    s->mon_left = (uint32_t)cfg->monitor_limit + 1u; /* the monitor's timeout runs from reset */
}

/* |x| > lim for 0 <= lim (checked by the controller's configuration): x + lim, taken modulo 2^32, is in
 * [0, 2 lim] exactly when x is in [-lim, lim] */
static bool outside(int32_t x, int32_t lim)
{
    return ((uint32_t)x + (uint32_t)lim) > (2u * (uint32_t)lim);
}

uint16_t mrs_supervisor_check(mrs_supervisor_t *s, const mrs_supervisor_cfg_t *cfg, const mrs_sensors_t *in,
                              bool *restart)
{
    const int32_t x = in->x_rel;
    uint16_t f = 0u;
    if ((x < cfg->x_min) || (x > cfg->x_max)) {
        f |= MRS_FAULT_X_RANGE;
    }
    if (outside(in->v_rel, cfg->v_max)) {
        f |= MRS_FAULT_V_RANGE;
    }
    if (outside(in->a_floor, cfg->a_max) || outside(in->a_seat, cfg->a_max)) {
        f |= MRS_FAULT_A_RANGE;
    }
    f |= s->mon_flags;
    if (MRS_UNLIKELY(s->mon_left == 0u)) { /* monitor_limit + 1 checks since the last readings: older than the limit */
        f |= MRS_FAULT_MONITOR_STALE;
    } else {
        s->mon_left--;
    }
    /* before the first sample (INIT, age at its end of scale) the supervisor waits: not a stale fault */
    const bool waiting = (s->state == MRS_STATE_INIT) && (in->sample_age == UINT16_MAX);
    if ((in->sample_age > cfg->stale_limit) && !waiting) {
        f |= MRS_FAULT_STALE;
    }
    if ((f & (MRS_FAULT_X_RANGE | MRS_FAULT_STALE)) == 0u) {
        if (s->have_prev && outside(mrs_sub_sat_s32(x, s->x_prev), cfg->dx_max)) {
            f |= MRS_FAULT_X_RATE;
        } else {
            s->x_prev = x; /* only plausible, fresh samples become the reference */
            s->have_prev = true;
        }
    }
    if (in->cmd_age > cfg->cmd_timeout) {
        f |= MRS_FAULT_CMD_TIMEOUT;
    }
    *restart = false;
    if (f != 0u) {
        s->faults |= f;
        s->good = 0u;
        if ((f & MRS_FAULT_X_RATE) != 0u) {
            s->have_prev = false; /* re-acquire the reference from the next fresh sample */
        }
    } else if (s->faults != 0u) {
        s->good++;
        if (s->good >= cfg->recover_count) {
            s->faults = 0u;
            s->good = 0u;
        }
    } else {
        /* no fault active and none raised */
    }
    const uint8_t prev = s->state;
    if ((s->faults != 0u) || !in->enable) {
        s->state = (s->faults == 0u && prev == MRS_STATE_INIT) ? MRS_STATE_INIT : MRS_STATE_FAILSAFE;
    } else {
        s->state = MRS_STATE_RUN;
        *restart = (prev != MRS_STATE_RUN);
    }
    return f;
}

void mrs_supervisor_monitor(mrs_supervisor_t *s, const mrs_supervisor_cfg_t *cfg, const mrs_monitor_t *m)
{
    uint16_t f = 0u;
    if (outside(m->force, cfg->f_max)) {
        f |= MRS_FAULT_F_RANGE;
    }
    s->mon_flags = f;
    s->mon_left = (uint32_t)cfg->monitor_limit + 1u;
}

int32_t mrs_supervisor_output(mrs_supervisor_t *s, const mrs_supervisor_cfg_t *cfg, int32_t i_request)
{
    const int32_t target = (s->state == MRS_STATE_RUN) ? i_request : cfg->i_failsafe;
    const int32_t t = mrs_clamp_s32(target, 0, cfg->i_max);
    const int32_t lo = mrs_sub_sat_s32(s->i_out, cfg->slew);
    const int32_t hi = mrs_add_sat_s32(s->i_out, cfg->slew);
    s->i_out = mrs_clamp_s32(mrs_clamp_s32(t, lo, hi), 0, cfg->i_max);
    return s->i_out;
}

/**
 * @file pid.c
 * @brief PID baseline in fixed point; see pid.h.
 */
#include "mrs/pid.h"

void mrs_pid_reset(mrs_pid_t *s)
{
    s->f_i = 0;
    s->dq = 0;
    s->y_prev = 0;
    s->f_cmd = 0;
    s->y = 0;
    s->started = false;
}

int32_t mrs_pid_update(mrs_pid_t *s, const mrs_pid_coeffs_t *c, int32_t y)
{
    if (!s->started) {
        s->y_prev = y;
        s->started = true;
    }
    const int32_t dy = mrs_sub_sat_s32(y, s->y_prev);
    s->y_prev = y;
    s->dq = mrs_add_sat_s32(s->dq, mrs_mul_coef(mrs_sub_sat_s32(dy, s->dq), c->c_filt));
    int32_t f = mrs_add_sat_s32(mrs_mul_coef(y, c->c_p), s->f_i);
    f = mrs_add_sat_s32(f, mrs_mul_coef(s->dq, c->c_d));
    f = mrs_clamp_s32(f, -c->f_max, c->f_max);
    s->f_cmd = f;
    s->y = y;
    return f;
}

void mrs_pid_commit(mrs_pid_t *s, const mrs_pid_coeffs_t *c, int32_t f_applied)
{
    const int32_t aw = mrs_mul_coef(mrs_sub_sat_s32(f_applied, s->f_cmd), c->c_aw);
    s->f_i = mrs_add_sat_s32(s->f_i, mrs_add_sat_s32(mrs_mul_coef(s->y, c->c_i), aw));
}

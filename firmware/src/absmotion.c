/**
 * @file absmotion.c
 * @brief Absolute-motion estimator; see absmotion.h.
 */
#include "mrs/absmotion.h"

#include "mrs/formats.h"

bool mrs_absmotion_coeffs_ok(const mrs_absmotion_coeffs_t *c)
{
    /* one shift for the group; |m| < 2^31 keeps each pair's 64-bit sum from wrapping */
    return (c->e.sh == c->g_a.sh) && (c->e.sh == c->g_v.sh) && (c->e.m != INT32_MIN) && (c->g_a.m != INT32_MIN) &&
           (c->g_v.m != INT32_MIN);
}

void mrs_absmotion_reset(mrs_absmotion_t *s)
{
    s->v0 = 0;
    s->vs = 0;
    s->zs = 0;
}

void mrs_absmotion_update(mrs_absmotion_t *s, const mrs_absmotion_coeffs_t *c, int32_t v_rel, int32_t a_floor)
{
    s->v0 = mrs_mul2_coef(s->v0, c->e, a_floor, c->g_a);
    s->zs = mrs_mul2_coef(s->zs, c->e, s->vs, c->g_v);
    s->vs = mrs_add_sat_s32(mrs_shl_sat_s32(v_rel, (uint32_t)(MRS_V0_FRAC_BITS - MRS_VEL_FRAC_BITS)), s->v0);
}

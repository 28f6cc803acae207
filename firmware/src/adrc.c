/**
 * @file adrc.c
 * @brief Linear ADRC in fixed point; see adrc.h for the equations and scaling.
 */
#include "mrs/adrc.h"

static bool mant30(mrs_coef_t k)
{
    return (k.m < (1 << 30)) && (k.m > -(1 << 30));
}

bool mrs_adrc_coeffs_ok(const mrs_adrc_coeffs_t *c)
{
    return (c->f_ep.sh == c->f_xi3.sh) && (c->f_xi2.sh == c->f_xi3.sh) && mant30(c->f_ep) && mant30(c->f_xi2) &&
           mant30(c->f_xi3) && (c->xi2_sh <= c->xi3_sh) && (c->xi3_sh <= 30u) && (c->f_max > 0);
}

void mrs_adrc_reset(mrs_adrc_t *s)
{
    s->xi1 = 0;
    s->xi2 = 0;
    s->xi3 = 0;
    s->started = false;
}

int32_t mrs_adrc_update(mrs_adrc_t *s, const mrs_adrc_coeffs_t *c, int32_t y, int32_t r)
{
    if (!s->started) {
        s->xi1 = y;
        s->xi2 = 0;
        s->xi3 = 0;
        s->started = true;
    }
    const int32_t e = mrs_sub_sat_s32(y, s->xi1);
    s->xi1 = mrs_add_sat_s32(s->xi1, mrs_mul_coef(e, c->l1));
    s->xi2 = mrs_add_sat_s32(s->xi2, mrs_mul_coef(e, c->l2));
    s->xi3 = mrs_add_sat_s32(s->xi3, mrs_mul_coef(e, c->l3));
    const int32_t ep = mrs_sub_sat_s32(r, s->xi1);
    /* |m| < 2^30 (mrs_adrc_coeffs_ok): the three products sum below 3 2^61, no wrap */
    const int64_t p = ((int64_t)ep * (int64_t)c->f_ep.m) - ((int64_t)s->xi2 * (int64_t)c->f_xi2.m) -
                      ((int64_t)s->xi3 * (int64_t)c->f_xi3.m);
    const uint32_t sh = c->f_ep.sh;
    int32_t f;
    if (sh == 0u) {
        f = mrs_sat_s32(p);
    } else if (sh < 32u) {
        f = mrs_round_sat_s32_lt32(p, sh);
    } else {
        f = mrs_sat_s32(mrs_rshift_round_s64(p, sh));
    }
    return mrs_clamp_s32(f, -c->f_max, c->f_max);
}

void mrs_adrc_predict(mrs_adrc_t *s, const mrs_adrc_coeffs_t *c, int32_t f_applied)
{
    /* w = xi3 + U (xi3's format); xi1 += xi2 + w / 2 (summed in xi2's format, then rounded into xi1's); xi2 += w */
    const int32_t w = mrs_add_sat_s32(s->xi3, mrs_mul_coef(f_applied, c->force_to_u));
    const uint32_t d = c->xi3_sh - c->xi2_sh;
    const int32_t v = mrs_add_sat_s32(s->xi2, mrs_shr_round_s32(w, d + 1u));
    s->xi1 = mrs_add_sat_s32(s->xi1, mrs_shr_round_s32(v, c->xi2_sh));
    s->xi2 = mrs_add_sat_s32(s->xi2, mrs_shr_round_s32(w, d));
}

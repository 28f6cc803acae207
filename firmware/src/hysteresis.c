/**
 * @file hysteresis.c
 * @brief Bouc-Wen hysteresis observer; see hysteresis.h.
 */
#include "mrs/hysteresis.h"

#include "mrs/expln.h"

#define MRS_ONE_Q30 ((int32_t)1 << 30)

void mrs_hyst_reset(mrs_hyst_t *s)
{
    s->zeta = 0;
    s->x_prev = 0;
    s->started = false;
}

/*
 * target + (zeta - target) e (e in Q2.30, rounded to nearest, ties toward +infinity) for the branch
 * against zeta: target = +rho moving up with zeta < 0, -rho moving down with zeta > 0. On magnitudes:
 * X = rho + |zeta| < 3 2^30 (rho < 2, coefdesign) and X e < 2^62 in uint64; the result lies between
 * zeta and target. Moving up it is rho - ceil(X e 2^-30 - 1/2), the same value as the signed rounding
 * of -X e. Saturating nothing, the same value as the 64-bit signed form in the twin (fxcontrol._relax).
 */
static int32_t relax_against(int32_t zeta, bool up, int32_t rho, int32_t e)
{
    const uint32_t az = (zeta < 0) ? (0u - (uint32_t)zeta) : (uint32_t)zeta;
    const uint64_t p = (uint64_t)((uint32_t)rho + az) * (uint64_t)(uint32_t)e;
    /* the rounded product can exceed INT32_MAX (rho + |zeta| up to 3 2^30): the difference is taken in
     * uint32, the two's complement of the result, which lies between zeta and the target */
    if (up) {
        return (int32_t)((uint32_t)rho - (uint32_t)((p + (((uint64_t)1 << 29) - 1u)) >> 30));
    }
    return (int32_t)((uint32_t)((p + ((uint64_t)1 << 29)) >> 30) - (uint32_t)rho);
}

/*
 * target + (zeta - target) e toward s1 = +-1 from zeta on s1's side (or 0): |zeta| <= 1 always (every branch keeps it in
 * [-1, 1]) and e in [0, 1], so zeta - s1, the product's rounded value and the result all lie in
 * [-2^30, 2^30]: the same value as the twin's 64-bit, saturating form.
 */
static int32_t relax_with(int32_t zeta, int32_t s1, int32_t e)
{
    const int32_t d = zeta - s1;
    return s1 + (int32_t)(((int64_t)d * (int64_t)e + ((int64_t)1 << 29)) >> 30);
}

int32_t mrs_hyst_update(mrs_hyst_t *s, const mrs_hyst_coeffs_t *c, int32_t x)
{
    if (!s->started) {
        s->x_prev = x;
        s->started = true;
        return s->zeta;
    }
    /* the play: x_p = clamp(x_p, x - p, x + p); with p = 0 this is x itself */
    const int32_t xp = mrs_clamp_s32(s->x_prev, mrs_sub_sat_s32(x, c->play), mrs_add_sat_s32(x, c->play));
    const int32_t dx = mrs_sub_sat_s32(xp, s->x_prev);
    s->x_prev = xp;
    if (dx == 0) {
        return s->zeta;
    }
    const bool up = dx > 0;
    const int32_t u = up ? dx : mrs_neg_sat_s32(dx);
    const int32_t sgn_one = up ? MRS_ONE_Q30 : -MRS_ONE_Q30;
    const int32_t z = s->zeta;
    if ((z == 0) || ((z ^ dx) >= 0)) { /* z on the side dx moves to: the signs of z and dx agree */
        s->zeta = relax_with(z, sgn_one, mrs_exp_neg_q30(mrs_mul_coef(u, c->k_with)));
        return s->zeta;
    }
    /* moving against zeta: zeta reaches zero where k_against u0 = ln(1 + |zeta| / rho) */
    /* -z cannot overflow: every branch leaves zeta strictly between -2 and 2 (rho < 2), never INT32_MIN */
    const int32_t az = (z > 0) ? z : -z;
    const int32_t t = mrs_mul_coef(az, c->inv_rho); /* mrs_log1p_q30 takes t <= 0 as 0, t >= 1 as 1 */
    const int32_t l24 = mrs_shr_round_s32(mrs_log1p_q30(t), 6u); /* Q7.24, as the exponent */
    const int32_t xa = mrs_mul_coef(u, c->k_against);
    if (xa < l24) {
        s->zeta = relax_against(z, up, c->rho, mrs_exp_neg_q30(xa)); /* still on the old side of zero */
        return s->zeta;
    }
    /* crossed zero after u0: the rest on the other branch, k_with (u - u0) = rho (k_against u - ln(..)) */
    const int32_t e2 = mrs_exp_neg_q30(mrs_mul_shift_s32(xa - l24, c->rho, 30u));
    const int32_t mag = MRS_ONE_Q30 - e2;
    s->zeta = up ? mag : -mag;
    return s->zeta;
}

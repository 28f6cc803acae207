/**
 * @file damper.c
 * @brief Bouc-Wen damper model in fixed point; see damper.h.
 */
#include "mrs/damper.h"

#define MRS_QUAD_LIM ((int32_t)1 << 30)

mrs_damper_quad_t mrs_damper_motion(const mrs_damper_coeffs_t *c, int32_t x, int32_t v, int32_t zeta)
{
    mrs_damper_quad_t q;
    q.a = mrs_add_sat_s32(mrs_mul_coef(v, c->c0_v[2]), mrs_mul_coef(zeta, c->alpha_z[2]));
    q.b = mrs_add_sat_s32(mrs_mul_coef(v, c->c0_v[1]), mrs_mul_coef(zeta, c->alpha_z[1]));
    int32_t k = mrs_add_sat_s32(mrs_mul_coef(v, c->c0_v[0]), mrs_mul_coef(zeta, c->alpha_z[0]));
    k = mrs_add_sat_s32(k, mrs_sub_sat_s32(mrs_mul_coef(x, c->k0_x), c->k0_x0));
    q.a = mrs_clamp_s32(q.a, -MRS_QUAD_LIM, MRS_QUAD_LIM);
    q.b = mrs_clamp_s32(q.b, -MRS_QUAD_LIM, MRS_QUAD_LIM);
    q.c = mrs_clamp_s32(k, -MRS_QUAD_LIM, MRS_QUAD_LIM);
    return q;
}

int32_t mrs_damper_force(const mrs_damper_quad_t *q, int32_t current)
{
    const int32_t t = mrs_add_sat_s32(mrs_mul_shift_s32(q->a, current, 16u), q->b);
    return mrs_add_sat_s32(mrs_mul_shift_s32(t, current, 16u), q->c);
}

void mrs_damper_envelope(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, int32_t *lo, int32_t *hi)
{
    const int32_t f0 = q->c;
    const int32_t f1 = mrs_damper_force(q, c->i_max);
    int32_t l = (f0 <= f1) ? f0 : f1;
    int32_t h = (f0 <= f1) ? f1 : f0;
    if (q->a != 0) {
        /* vertex I = -b / (2a), Q15.16 A */
        const int64_t iv = mrs_div_s64(-(int64_t)q->b * 65536, 2 * (int64_t)q->a);
        if ((iv > 0) && (iv < (int64_t)c->i_max)) {
            const int32_t fv = mrs_damper_force(q, (int32_t)iv);
            l = (fv < l) ? fv : l;
            h = (fv > h) ? fv : h;
        }
    }
    *lo = l;
    *hi = h;
}

int32_t mrs_damper_limit(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, int32_t v, int32_t f_demand)
{
    const int32_t f = (((f_demand > 0) && (v > 0)) || ((f_demand < 0) && (v < 0))) ? f_demand : 0;
    int32_t lo;
    int32_t hi;
    mrs_damper_envelope(c, q, &lo, &hi);
    return mrs_clamp_s32(f, lo, hi);
}

static int abs_le(int64_t a, int64_t b) /* |a| <= |b| */
{
    const int64_t aa = (a < 0) ? -a : a;
    const int64_t bb = (b < 0) ? -b : b;
    return aa <= bb;
}

int32_t mrs_damper_inverse(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, int32_t f_desired)
{
    const int64_t a = q->a;
    const int64_t b = q->b;
    const int64_t k = (int64_t)q->c - (int64_t)f_desired; /* |k| < 2^31 + 2^30 */
    const int64_t imax = c->i_max;
    int64_t best = -1;
    const int64_t ab = (a < 0) ? -a : a;
    const int64_t bb = (b < 0) ? -b : b;
    if (ab * 4096 <= bb) { /* a negligible over the current range: linear */
        if (b != 0) {
            const int64_t r = mrs_div_s64(-k * 65536, b);
            if ((r >= 0) && (r <= imax)) {
                best = r;
            }
        }
    } else {
        const int64_t disc = b * b - 4 * a * k; /* |a|, |b| <= 2^30, |k| < 2^32: fits */
        if (disc >= 0) {
            const int64_t sq = (int64_t)mrs_isqrt_u64((uint64_t)disc);
            const int64_t qq = (b >= 0) ? -(b + sq) / 2 : -(b - sq) / 2;
            if (qq != 0) {
                const int64_t r1 = mrs_div_s64(qq * 65536, a);
                const int64_t r2 = mrs_div_s64(k * 65536, qq);
                if ((r1 >= 0) && (r1 <= imax)) {
                    best = r1;
                }
                if ((r2 >= 0) && (r2 <= imax) && ((best < 0) || (r2 < best))) {
                    best = r2;
                }
            } else {
                best = 0;
            }
        }
    }
    if (best >= 0) {
        return (int32_t)best;
    }
    const int64_t f_hi = (int64_t)mrs_damper_force(q, c->i_max) - (int64_t)f_desired;
    return abs_le(k, f_hi) ? 0 : c->i_max;
}

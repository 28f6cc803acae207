/**
 * @file damper.c
 * @brief Bouc-Wen damper model in fixed point; see damper.h.
 */
#include "mrs/damper.h"

#include "mrs/compiler.h"

#define MRS_QUAD_LIM ((int32_t)1 << 30)

/* inlined into the controller's sample on target (5 instructions of call and return a step) */
MRS_ALWAYS_INLINE mrs_damper_quad_t mrs_damper_motion(const mrs_damper_coeffs_t *c, int32_t x, int32_t v, int32_t zeta)
{
    mrs_damper_quad_t q;
    q.a = mrs_mul2_coef(v, c->c0_v[2], zeta, c->alpha_z[2]);
    q.b = mrs_mul2_coef(v, c->c0_v[1], zeta, c->alpha_z[1]);
    int32_t k = mrs_mul2_coef(v, c->c0_v[0], zeta, c->alpha_z[0]);
    k = mrs_add_sat_s32(k, mrs_sub_sat_s32(mrs_mul_coef(x, c->k0_x), c->k0_x0));
    q.a = mrs_clamp_s32(q.a, -MRS_QUAD_LIM, MRS_QUAD_LIM);
    q.b = mrs_clamp_s32(q.b, -MRS_QUAD_LIM, MRS_QUAD_LIM);
    q.c = mrs_clamp_s32(k, -MRS_QUAD_LIM, MRS_QUAD_LIM);
    return q;
}

bool mrs_damper_coeffs_ok(const mrs_damper_coeffs_t *c)
{
    bool ok = c->i_max > 0;
    for (uint32_t k = 0u; k < 3u; k++) {
        /* one shift per pair; |m| < 2^31 keeps the pair's 64-bit sum from wrapping */
        ok = ok && (c->c0_v[k].sh == c->alpha_z[k].sh) && (c->c0_v[k].m != INT32_MIN) &&
             (c->alpha_z[k].m != INT32_MIN);
    }
    return ok;
}

int32_t mrs_damper_force(const mrs_damper_quad_t *q, int32_t current)
{
    const int32_t t = mrs_add_sat_s32(mrs_mul_shift_s32(q->a, current, 16u), q->b);
    return mrs_add_sat_s32(mrs_mul_shift_s32(t, current, 16u), q->c);
}

/* Significant bits the vertex keeps of the larger of a and b, the inverse of the largest of a, b and k. */
#define MRS_VERTEX_BITS 14u
#define MRS_INV_BITS 20u

void mrs_damper_range(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, mrs_damper_range_t *r)
{
    const int32_t f0 = q->c;
    const int32_t f1 = mrs_damper_force(q, c->i_max);
    const bool up = f1 > f0;
    r->lo = up ? f0 : f1;
    r->i_lo = up ? 0 : c->i_max;
    r->hi = up ? f1 : f0;
    r->i_hi = up ? c->i_max : 0;
    r->f_imax = f1;
    if (f0 == f1) {
        r->i_lo = 0; /* a tie: the smaller current */
    }
    /* vertex I = -b / (2a), Q15.16 A, from a and b normalised to 14 bits (32-bit division) */
    const uint32_t s = mrs_norm_shift_u32(mrs_mag_u32(q->a) | mrs_mag_u32(q->b), MRS_VERTEX_BITS);
    const int32_t an = q->a >> s;
    if (an != 0) {
        const int32_t iv = (-(q->b >> s) * 65536) / (2 * an);
        if ((iv > 0) && (iv < c->i_max)) {
            const int32_t fv = mrs_damper_force(q, iv);
            if ((fv < r->lo) || ((fv == r->lo) && (iv < r->i_lo))) {
                r->lo = fv;
                r->i_lo = iv;
            }
            if ((fv > r->hi) || ((fv == r->hi) && (iv < r->i_hi))) {
                r->hi = fv;
                r->i_hi = iv;
            }
        }
    }
}

void mrs_damper_envelope(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, int32_t *lo, int32_t *hi)
{
    mrs_damper_range_t r;
    mrs_damper_range(c, q, &r);
    *lo = r.lo;
    *hi = r.hi;
}

int32_t mrs_damper_clip(const mrs_damper_range_t *r, int32_t v, int32_t f_demand)
{
    /* dissipative: F v > 0, the signs of F and v agree and v is not 0 (F = 0 gives 0 either way) */
    const int32_t f = ((v != 0) && ((f_demand ^ v) >= 0)) ? f_demand : 0;
    return mrs_clamp_s32(f, r->lo, r->hi);
}

int32_t mrs_damper_limit(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, int32_t v, int32_t f_demand)
{
    mrs_damper_range_t r;
    mrs_damper_range(c, q, &r);
    return mrs_damper_clip(&r, v, f_demand);
}

int32_t mrs_damper_inverse_in(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, const mrs_damper_range_t *r,
                              int32_t f_desired)
{
    (void)c;
    if (f_desired <= r->lo) {
        return r->i_lo;
    }
    if (f_desired >= r->hi) {
        return r->i_hi;
    }
    /* lo < f < hi: between i_lo and i_hi F is monotone (a vertex inside [0, i_max] is one of the two), so
     * the root is the one whose slope 2 a I + b = +-sqrt(b^2 - 4 a k) has the bracket's sign */
    const bool up = r->i_hi > r->i_lo;
    const int32_t i0 = up ? r->i_lo : r->i_hi;
    const int32_t i1 = up ? r->i_hi : r->i_lo;
    /* c and f are both in [lo, hi]: k saturates only where the range spans 32 kN */
    const int32_t k = mrs_sub_sat_s32(q->c, f_desired);
    /* a, b, k normalised to 20 bits: the discriminant fits 64 bits, its root's top 16 bits come from
     * mrs_isqrt_u32 of its top 31, the quotients from div_q16 */
    const uint32_t s = mrs_norm_shift_u32(mrs_mag_u32(q->a) | mrs_mag_u32(q->b) | mrs_mag_u32(k), MRS_INV_BITS);
    const int32_t an = q->a >> s;
    const int32_t bn = q->b >> s;
    const int32_t kn = k >> s;
    int32_t i = i0;
    if ((an == 0) || (mrs_mag_u32(q->a) <= (mrs_mag_u32(q->b) >> 12))) { /* a negligible over the current range: linear */
        if (bn != 0) {
            i = mrs_div_q16(-kn, bn);
        }
    } else {
        /* |disc| < 2^40 + 2^42; below 0 only by truncation */
        const int64_t disc = ((int64_t)bn * (int64_t)bn) - (4 * (int64_t)an * (int64_t)kn);
        const int32_t sq = (disc > 0) ? (int32_t)(mrs_isqrt_u32((uint32_t)(disc >> 12)) << 6) : 0;
        /* qq = -(b + sgn(b) sq) / 2 without cancellation, |qq| < 2^21: the roots are qq / a, whose slope
         * is -sgn(b) sq, and k / qq, whose slope is sgn(b) sq */
        const bool b_pos = bn >= 0;
        const int32_t qq = b_pos ? (-(bn + sq) / 2) : (-(bn - sq) / 2);
        if (up != b_pos) {
            i = mrs_div_q16(qq, an);
        } else if (qq != 0) {
            i = mrs_div_q16(kn, qq);
        } else {
            /* b = 0 and a double root at 0: i0 */
        }
    }
    return mrs_clamp_s32(i, i0, i1);
}

int32_t mrs_damper_inverse(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, int32_t f_desired)
{
    mrs_damper_range_t r;
    mrs_damper_range(c, q, &r);
    return mrs_damper_inverse_in(c, q, &r, f_desired);
}

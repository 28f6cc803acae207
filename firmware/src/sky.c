/**
 * @file sky.c
 * @brief The adaptive skyhook; see sky.h.
 */
#include "mrs/sky.h"

#include "mrs/compiler.h"

#define MRS_SKY_MANT_LIMIT ((int32_t)1 << 28)

#if MRS_SKY_BANDS != 4u
#error "mrs_sky_update's band selection is unrolled for 4 bands (3 edges): extend it with MRS_SKY_BANDS"
#endif

static bool sky_mant28(int32_t m)
{
    return (m > -MRS_SKY_MANT_LIMIT) && (m < MRS_SKY_MANT_LIMIT);
}

/* |x| saturated to int32 (|INT32_MIN| is INT32_MAX) */
static int32_t sky_mag_s32(int32_t x)
{
    const uint32_t u = mrs_mag_u32(x);
    return (u > (uint32_t)INT32_MAX) ? INT32_MAX : (int32_t)u;
}

/* the mass scale of a weight setting: w0 + w1 W, Q2.29, W in 0..255 kg (checked by mrs_sky_coeffs_ok) */
static int32_t sky_weight_scale(const mrs_sky_coeffs_t *c, uint32_t weight_kg)
{
    return mrs_add_sat_s32(c->w0, mrs_sat_s32((int64_t)c->w1 * (int64_t)(weight_kg & 0xFFu)));
}

bool mrs_sky_coeffs_ok(const mrs_sky_coeffs_t *c)
{
    bool ok = (c->n_edges < MRS_SKY_BANDS) && (c->sev_a >= 0) && (c->x_stop >= 0) && (c->na2_end <= 0) &&
              (c->na2_end > -MRS_SKY_MANT_LIMIT) && (c->f_max > 0) &&
              (c->w_default <= 255u);
    for (uint32_t k = 0u; ok && (k <= c->n_edges); k++) {
        const mrs_sky_gains_t *g = &c->band[k];
        ok = sky_mant28(g->f_x) && sky_mant28(g->f_v) && sky_mant28(g->f_v0) && (g->f_sh >= 1u) && (g->f_sh <= 31u);
    }
    for (uint32_t k = 0u; ok && (k < c->n_edges); k++) {
        ok = (c->sev_edge[k] > 0) && ((k == 0u) || (c->sev_edge[k] >= c->sev_edge[k - 1u]));
    }
    /* the scale is affine in W: its ends bound it */
    const int32_t lo = sky_weight_scale(c, 0u);
    const int32_t hi = sky_weight_scale(c, 255u);
    return ok && (lo >= 0) && (hi >= 0) && (lo < INT32_MAX) && (hi < INT32_MAX);
}

void mrs_sky_reset(mrs_sky_t *s, const mrs_sky_coeffs_t *c)
{
    s->sev = 0;
    s->scale = sky_weight_scale(c, c->w_default);
}

void mrs_sky_weight(mrs_sky_t *s, const mrs_sky_coeffs_t *c, uint32_t weight_kg)
{
    s->scale = sky_weight_scale(c, weight_kg);
}

/* inlined into the controller's sample on target, as the comfort law is */
MRS_ALWAYS_INLINE int32_t mrs_sky_update(mrs_sky_t *s, const mrs_sky_coeffs_t *c, int32_t x, int32_t v, int32_t v0)
{
    const mrs_sky_gains_t *g = &c->band[0];
    if (c->n_edges != 0u) {
        /* x^2: Q14.48 -> m^2 2^38, rounded and saturated (beyond 62.5 mm the severity is the top band's) */
        const int64_t x2w = (((int64_t)x * x) + ((int64_t)1 << 9)) >> 10; /* >= 0: saturated at the top only */
        const int32_t x2 = (x2w > (int64_t)INT32_MAX) ? INT32_MAX : (int32_t)x2w;
        /* x2 and sev are in [0, INT32_MAX]: their difference cannot wrap, and sev moves towards x2 by a
         * fraction sev_a < 1 of it (rounded), so the sum stays between the two: no saturation needed */
        const int32_t sev =
            s->sev + (int32_t)((((int64_t)(x2 - s->sev) * c->sev_a) + ((int64_t)1 << 30)) >> 31); /* |.| < 2^31 */
        s->sev = sev;
        /* the edges ascend (mrs_sky_coeffs_ok): the band is the number of edges at or below sev, found by
         * testing them in order (n_edges >= 1 here; unrolled for MRS_SKY_BANDS = 4) */
        const uint32_t n = c->n_edges;
        if (sev >= c->sev_edge[0]) {
            g = &c->band[1];
            if ((n > 1u) && (sev >= c->sev_edge[1])) {
                g = ((n > 2u) && (sev >= c->sev_edge[2])) ? &c->band[3] : &c->band[2];
            }
        }
    }
    /* 28-bit mantissas (mrs_sky_coeffs_ok): |sum| < 3 2^59, no wrap */
    const int64_t pf = ((int64_t)x * g->f_x) + ((int64_t)v * g->f_v) + ((int64_t)v0 * g->f_v0);
    int32_t f = mrs_neg_sat_s32(mrs_round_sat_s32_lt32(pf, g->f_sh));
    /* the end zone (g_end 0: none, at the same cost) while the seat moves toward the nearer stop: v_o = v sgn(x)
     * > 0 (x = 0 counts as below mid-ride), and v_o^2 = v^2 */
    if ((x > 0) ? (v > 0) : (v < 0)) {
        /* d = x_stop - |x| is in (-2^31, 2^31) (both terms in [0, 2^31)); v^2 <= 2^62 and |d na2_end| < 2^59
         * (|na2_end| < 2^28, mrs_sky_coeffs_ok): the Q.40 sum cannot wrap */
        const int64_t ex = ((int64_t)v * v) + ((int64_t)(c->x_stop - sky_mag_s32(x)) * c->na2_end);
        if (MRS_UNLIKELY(ex >= 0)) { /* ex = 0 adds 0: the sign of ex's high word decides */
            const int32_t fe = mrs_mul_coef(mrs_round_sat_s32_lt32(ex, 20u), c->g_end);
            f = (x > 0) ? mrs_add_sat_s32(f, fe) : mrs_sub_sat_s32(f, fe);
        }
    }
    /* the mass scale, rounded and saturated, then the demand limit (f_max <= INT32_MAX: saturating first changes
     * nothing; |f scale| < 2^62) */
    return mrs_clamp_s32(mrs_round_sat_s32_lt32((int64_t)f * s->scale, 29u), -c->f_max, c->f_max);
}

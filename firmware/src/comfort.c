/**
 * @file comfort.c
 * @brief The comfort law; see comfort.h.
 */
#include "mrs/comfort.h"

#include "mrs/compiler.h"

#define MRS_COMFORT_MANT_LIMIT ((int32_t)1 << 28)

static bool mant28(int32_t m)
{
    return (m > -MRS_COMFORT_MANT_LIMIT) && (m < MRS_COMFORT_MANT_LIMIT);
}

bool mrs_comfort_coeffs_ok(const mrs_comfort_coeffs_t *c)
{
    return mant28(c->q_q) && mant28(c->q_as) && mant28(c->q_x) && mant28(c->q_fm) && (c->q_sh >= 1u) &&
           (c->q_sh <= 31u) && mant28(c->f_x) && mant28(c->f_v) && mant28(c->f_q) && mant28(c->f_as) &&
           mant28(c->f_fm) && mant28(c->f_v0) && mant28(c->f_a0) && (c->f_sh >= 1u) && (c->f_sh <= 31u) &&
           (c->f_max > 0);
}

void mrs_comfort_reset(mrs_comfort_t *s)
{
    s->q = 0;
}

/* inlined into the controller's sample on target: its eight arguments went through the stack (10 instructions) */
MRS_ALWAYS_INLINE int32_t mrs_comfort_update(mrs_comfort_t *s, const mrs_comfort_coeffs_t *c, int32_t x, int32_t v,
                                             int32_t a_seat, int32_t a_floor, int32_t v0, int32_t f_model)
{
    /* 28-bit mantissas (mrs_comfort_coeffs_ok): |sum| < 7 2^59, no wrap */
    const int64_t pq = ((int64_t)s->q * c->q_q) + ((int64_t)a_seat * c->q_as) + ((int64_t)x * c->q_x) +
                       ((int64_t)f_model * c->q_fm);
    s->q = mrs_round_sat_s32_lt32(pq, c->q_sh);
    const int64_t pf = ((int64_t)x * c->f_x) + ((int64_t)v * c->f_v) + ((int64_t)s->q * c->f_q) +
                       ((int64_t)a_seat * c->f_as) + ((int64_t)f_model * c->f_fm) + ((int64_t)v0 * c->f_v0) +
                       ((int64_t)a_floor * c->f_a0);
    return mrs_clamp_s32(mrs_neg_sat_s32(mrs_round_sat_s32_lt32(pf, c->f_sh)), -c->f_max, c->f_max);
}

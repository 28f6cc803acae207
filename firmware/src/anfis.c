/**
 * @file anfis.c
 * @brief Compiled ANFIS evaluation; see anfis.h.
 */
#include "mrs/anfis.h"

#include "mrs/expln.h"

#define MRS_ANFIS_MAX_MFS 32u

int32_t mrs_anfis_eval(const mrs_anfis_model_t *m, const int32_t in[MRS_ANFIS_INPUTS])
{
    int32_t u[MRS_ANFIS_INPUTS];
    for (uint32_t j = 0u; j < (uint32_t)MRS_ANFIS_INPUTS; j++) {
        u[j] = mrs_clamp_s32(in[j], m->lo[j], m->hi[j]);
    }
    int32_t mu[MRS_ANFIS_MAX_MFS] = {0};
    const uint32_t nmf = (m->n_mfs <= MRS_ANFIS_MAX_MFS) ? m->n_mfs : MRS_ANFIS_MAX_MFS;
    for (uint32_t k = 0u; k < nmf; k++) {
        const int32_t d = mrs_sub_sat_s32(u[m->mf_input[k]], m->mf_center[k]);
        int32_t t = mrs_mul_coef(d, m->mf_inv_sigma[k]); /* Q7.24 */
        t = (t < 0) ? mrs_neg_sat_s32(t) : t;
        /* t^2 / 2 in Q7.24; beyond t = 8 the weight is below e^-32: zero */
        const int32_t e = (t >= ((int32_t)8 << 24)) ? ((int32_t)32 << 24)
                                                    : (int32_t)mrs_rshift_round_s64((int64_t)t * (int64_t)t, 25u);
        mu[k] = mrs_exp_neg_q30(e);
    }
    int64_t num = 0;
    int64_t den = 0;
    for (uint32_t r = 0u; r < m->n_rules; r++) {
        const uint8_t *mf = &m->rule_mf[r * (uint32_t)MRS_ANFIS_INPUTS];
        int32_t w = (int32_t)1 << 30;
        for (uint32_t j = 0u; j < (uint32_t)MRS_ANFIS_INPUTS; j++) {
            const uint32_t i = mf[j]; /* a model indexing past its MFs gets a zero grade, never a stray read */
            const int32_t g = (i < nmf) ? mu[i] : 0;
            w = (int32_t)mrs_rshift_round_s64((int64_t)w * (int64_t)g, 30u);
        }
        int32_t f = m->rule_bias[r];
        const mrs_coef_t *a = &m->rule_coef[r * (uint32_t)MRS_ANFIS_INPUTS];
        for (uint32_t j = 0u; j < (uint32_t)MRS_ANFIS_INPUTS; j++) {
            f = mrs_add_sat_s32(f, mrs_mul_coef(u[j], a[j]));
        }
        const int64_t ws = (int64_t)(w >> 8);
        num += ws * (int64_t)f; /* |ws| < 2^22, |f| < 2^31, 32 rules: < 2^58 */
        den += ws;
    }
    if (den == 0) {
        return 0;
    }
    const int64_t y = mrs_div_s64(num, den);
    return (int32_t)((y < 0) ? 0 : ((y > (int64_t)m->i_max) ? (int64_t)m->i_max : y));
}

/**
 * @file expln.c
 * @brief exp(-x) and ln(1 + t) by table; see expln.h.
 */
#include "mrs/expln.h"

#include "mrs/fixed.h"
#include "mrs_tables.h"

#if MRS_TABLES_FORMAT != 2
#error "mrs_tables.h has another format: regenerate with python -m mrseat.gen.tables"
#endif

/* Linear interpolation of a 257-entry table at index i + w / 2^wbits. */
static int32_t interp(const int32_t *tab, uint32_t i, int32_t w, uint32_t wbits)
{
    const int32_t y0 = tab[i];
    const int32_t dy = tab[i + 1u] - y0; /* |dy| < 2^23: no overflow */
    return y0 + (int32_t)mrs_rshift_round_s64((int64_t)dy * (int64_t)w, wbits);
}

int32_t mrs_exp_neg_q30(int32_t x_q24)
{
    if (x_q24 <= 0) {
        return mrs_tab_exp_int_q30[0];
    }
    const uint32_t n = (uint32_t)x_q24 >> 24;
    if (n >= (uint32_t)MRS_EXP_INT_N) {
        return 0;
    }
    const uint32_t f = (uint32_t)x_q24 & 0xFFFFFFu;
    const int32_t fr = interp(mrs_tab_exp_frac_q30, f >> 16, (int32_t)(f & 0xFFFFu), 16u);
    if (n == 0u) {
        return fr; /* exp(-0) = 2^30 exactly (mrseat.gen.tables): the product would return fr */
    }
    return (int32_t)mrs_rshift_round_s64((int64_t)mrs_tab_exp_int_q30[n] * (int64_t)fr, 30u);
}

int32_t mrs_log1p_q30(int32_t t_q30)
{
    const int32_t one = (int32_t)1 << 30;
    if (t_q30 <= 0) {
        return 0;
    }
    if (t_q30 >= one) {
        return mrs_tab_log1p_q30[MRS_TABLE_FRAC_N];
    }
    const uint32_t t = (uint32_t)t_q30;
    return interp(mrs_tab_log1p_q30, t >> 22, (int32_t)(t & 0x3FFFFFu), 22u);
}

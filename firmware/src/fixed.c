/**
 * @file fixed.c
 * @brief Out-of-line parts of the saturating fixed-point arithmetic.
 *
 * Scaling and overflow: see fixed.h. The 64-bit sum of a (|acc| < 2^31) and a
 * rounded product (|p| < 2^62 >> shift) cannot overflow int64_t.
 */
#include "mrs/fixed.h"

int32_t mrs_mac_shift_s32(int32_t acc, int32_t a, int32_t b, uint32_t shift)
{
    const int64_t p = mrs_rshift_round_s64((int64_t)a * (int64_t)b, shift);
    return mrs_sat_s32((int64_t)acc + p);
}

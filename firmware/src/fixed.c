/**
 * @file fixed.c
 * @brief Out-of-line parts of the saturating fixed-point arithmetic.
 *
 * Scaling and overflow: see fixed.h. The 64-bit sum of a (|acc| < 2^31) and a
 * rounded product (|p| < 2^62 >> shift) cannot overflow int64_t.
 */
#include "mrs/fixed.h"

#include <stdbool.h>

#include "mrs_tables.h"

int32_t mrs_mac_shift_s32(int32_t acc, int32_t a, int32_t b, uint32_t shift)
{
    const int64_t p = mrs_rshift_round_s64((int64_t)a * (int64_t)b, shift);
    return mrs_sat_s32((int64_t)acc + p);
}

/*
 * floor(sqrt(x)) for x < 2^32: normalise to m = x 2^s in [2^30, 2^32) (s even), seed from the generated
 * table at m >> 24, one Newton step, one correction. The integer Newton step never lands below
 * floor(sqrt(m)) from any positive seed ((r + m / r) / 2 >= sqrt(m)); from these seeds it lands at most
 * one above (src/mrseat/gen/tables.py), and floor(sqrt(x)) = floor(sqrt(m)) >> (s / 2).
 */
uint32_t mrs_isqrt_u32(uint32_t x)
{
    if (x == 0u) {
        return 0u;
    }
    const uint32_t s = (uint32_t)__builtin_clz(x) & ~1u;
    const uint32_t m = x << s;
    uint32_t r = mrs_tab_isqrt_seed[(m >> 24) - 64u];
    r = (r + (m / r)) >> 1;
    if (r > 0xFFFFu) {
        r = 0xFFFFu;
    }
    if ((r * r) > m) {
        r--;
    }
    return r >> (s >> 1);
}

/*
 * floor(n / v) for a normalised divisor (v >= 2^31) and (n >> 32) < v, so the quotient fits 32 bits:
 * two 32/16-bit digit divisions with the usual digit corrections (Hacker's Delight, divlu).
 */
static uint32_t udiv_u64_u32_norm(uint64_t n, uint32_t v)
{
    const uint32_t b = 0x10000u;
    const uint32_t u1 = (uint32_t)(n >> 32);
    const uint32_t u0 = (uint32_t)n;
    const uint32_t vn1 = v >> 16;
    const uint32_t vn0 = v & 0xFFFFu;
    const uint32_t un1 = u0 >> 16;
    const uint32_t un0 = u0 & 0xFFFFu;
    uint32_t q1 = u1 / vn1;
    uint32_t rhat = u1 - (q1 * vn1);
    while ((q1 >= b) || ((q1 * vn0) > ((rhat * b) + un1))) {
        q1--;
        rhat += vn1;
        if (rhat >= b) {
            break;
        }
    }
    const uint32_t un21 = ((u1 * b) + un1) - (q1 * v); /* the true value is < v: exact modulo 2^32 */
    uint32_t q0 = un21 / vn1;
    rhat = un21 - (q0 * vn1);
    while ((q0 >= b) || ((q0 * vn0) > ((rhat * b) + un0))) {
        q0--;
        rhat += vn1;
        if (rhat >= b) {
            break;
        }
    }
    return (q1 * b) + q0;
}

uint32_t mrs_isqrt_u64(uint64_t x)
{
    if ((x >> 32) == 0u) {
        return mrs_isqrt_u32((uint32_t)x);
    }
    /* m = x 2^s in [2^62, 2^64) with s even; floor(sqrt(x)) = floor(sqrt(m)) >> (s/2) */
    const uint32_t s = (uint32_t)__builtin_clzll(x) & ~1u;
    const uint64_t m = x << s;
    const uint32_t hi = (uint32_t)(m >> 32); /* in [2^30, 2^32) */
    if (hi == 0xFFFFFFFFu) { /* m >= 2^64 - 2^32 > (2^32 - 1)^2: the root is 2^32 - 1 */
        return 0xFFFFFFFFu >> (s >> 1);
    }
    const uint32_t h = mrs_isqrt_u32(hi); /* in [2^15, 2^16) */
    /* r0 > sqrt(m): (h + 1)^2 > hi, so (h + 1) 2^16 > sqrt((hi + 1) 2^32) > sqrt(m) */
    const uint32_t r0 = (h == 0xFFFFu) ? 0xFFFFFFFFu : ((h + 1u) << 16);
    /* one Newton step from above: r0 >= 2^31 and hi < r0 (hi < 2^32 - 1 here), so the quotient fits
     * 32 bits; the result is
     * >= floor(sqrt(m)) and, as r0 - sqrt(m) < 2^16 + 1, at most a few units above it */
    const uint32_t q = udiv_u64_u32_norm(m, r0);
    uint32_t r = (r0 >> 1) + (q >> 1) + (r0 & q & 1u);
    while (((uint64_t)r * (uint64_t)r) > m) {
        r--;
    }
    return r >> (s >> 1);
}

/* floor(n / v) for v != 0 and (n >> 32) < v: normalise v to v >= 2^31 (n with it: no bit is lost,
 * as n < v 2^32) and divide. */
static uint32_t udiv_u64_u32(uint64_t n, uint32_t v)
{
    const uint32_t s = (uint32_t)__builtin_clz(v);
    return udiv_u64_u32_norm(n << s, v << s);
}

int64_t mrs_div_s64(int64_t n, int64_t d)
{
    const bool neg = (n < 0) != (d < 0);
    const uint64_t un = (n < 0) ? (0u - (uint64_t)n) : (uint64_t)n;
    const uint64_t ud = (d < 0) ? (0u - (uint64_t)d) : (uint64_t)d;
    if ((ud >> 32) != 0u) {
        return n / d; /* a divisor of 33 bits or more: rare here, the general routine */
    }
    const uint32_t v = (uint32_t)ud;
    const uint32_t n1 = (uint32_t)(un >> 32);
    const uint32_t q1 = n1 / v; /* the high word: one 32/32 division */
    const uint32_t r1 = n1 - (q1 * v);
    const uint32_t q0 = udiv_u64_u32(((uint64_t)r1 << 32) | (uint64_t)(uint32_t)un, v);
    const uint64_t q = ((uint64_t)q1 << 32) | (uint64_t)q0;
    if (neg) {
        return (q > ((uint64_t)1 << 63)) ? INT64_MIN : (int64_t)(0u - q);
    }
    return (q > (uint64_t)INT64_MAX) ? INT64_MAX : (int64_t)q;
}

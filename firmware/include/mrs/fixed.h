/**
 * @file fixed.h
 * @brief Saturating fixed-point arithmetic for the mrseat controller.
 *
 * Formats are named by the number of fractional bits: `mrs_q31_t` is 1.31
 * (range [-1, 1 - 2^-31]), `mrs_q15_t` is 1.15. Wider formats used by the
 * controller (for example Q16.15 forces) are plain `int32_t` values whose
 * format is named in the field comment and the function suffix.
 *
 * Scaling and overflow, for every function here:
 * - Sums are formed in 64 bits and saturated to [INT32_MIN, INT32_MAX]; they
 *   never wrap.
 * - Products are exact 32x32->64 products, then shifted right by `shift`
 *   bits with round-to-nearest, ties toward +infinity (add 2^(shift-1), then
 *   arithmetic shift), then saturated to 32 bits.
 * - Left shifts saturate.
 * The arithmetic right shift of a negative value is implementation-defined in
 * C99; this file refuses to compile where it is not arithmetic (all GCC,
 * Clang and Arm compilers shift arithmetically).
 *
 * No floating point, no allocation; the only divisions are in mrs_isqrt_u32/u64 and mrs_div_s64.
 * Pure functions only.
 */
#ifndef MRS_FIXED_H
#define MRS_FIXED_H

#include <stdint.h>

#include "mrs/compiler.h"

/*
 * How the saturating sums are computed (the value is the same on every path, and the shared vectors
 * check it on host and targets): with the DSP extension (Cortex-M4) the 32-bit ones are the QADD/QSUB
 * instructions (ACLE), with GCC or Clang an overflow-checked add (add + branch on overflow), else the
 * 64-bit sum saturated. MRS_FIXED_PORTABLE forces the last form (used by the tests).
 */
#if defined(__ARM_FEATURE_DSP) && (__ARM_FEATURE_DSP == 1) && !defined(MRS_FIXED_PORTABLE)
#include <arm_acle.h>
#define MRS_FIXED_ACLE_DSP 1
#endif
#if (defined(__GNUC__) || defined(__clang__)) && !defined(MRS_FIXED_PORTABLE)
#define MRS_FIXED_BUILTIN_OVERFLOW 1
#endif

#ifdef __cplusplus
extern "C" {
#endif

/** 1.31 signed fraction, range [-1, 1 - 2^-31], resolution 2^-31. */
typedef int32_t mrs_q31_t;
/** 1.15 signed fraction, range [-1, 1 - 2^-15], resolution 2^-15. */
typedef int16_t mrs_q15_t;

/** Number of fractional bits of mrs_q31_t. */
#define MRS_Q31_FRAC_BITS 31
/** Number of fractional bits of mrs_q15_t. */
#define MRS_Q15_FRAC_BITS 15

/* Compile-time check that >> on negative signed values is arithmetic. */
typedef char mrs_fixed_asr_is_arithmetic[((-8 >> 1) == -4) ? 1 : -1];

/** Saturate a 64-bit value to the int32_t range. */
static inline int32_t mrs_sat_s32(int64_t x)
{
    if (x > (int64_t)INT32_MAX) {
        return INT32_MAX;
    }
    if (x < (int64_t)INT32_MIN) {
        return INT32_MIN;
    }
    return (int32_t)x;
}

/** Saturate a 32-bit value to the int16_t range. */
static inline int16_t mrs_sat_s16(int32_t x)
{
    if (x > (int32_t)INT16_MAX) {
        return INT16_MAX;
    }
    if (x < (int32_t)INT16_MIN) {
        return INT16_MIN;
    }
    return (int16_t)x;
}

/** a + b, saturated to int32_t (any common Q format). */
static inline int32_t mrs_add_sat_s32(int32_t a, int32_t b)
{
#if defined(MRS_FIXED_ACLE_DSP)
    return __qadd(a, b);
#elif defined(MRS_FIXED_BUILTIN_OVERFLOW)
    int32_t s;
    if (__builtin_add_overflow(a, b, &s) != 0) {
        return (a < 0) ? INT32_MIN : INT32_MAX;
    }
    return s;
#else
    return mrs_sat_s32((int64_t)a + (int64_t)b);
#endif
}

/** a - b, saturated to int32_t (any common Q format). */
static inline int32_t mrs_sub_sat_s32(int32_t a, int32_t b)
{
#if defined(MRS_FIXED_ACLE_DSP)
    return __qsub(a, b);
#elif defined(MRS_FIXED_BUILTIN_OVERFLOW)
    int32_t s;
    if (__builtin_sub_overflow(a, b, &s) != 0) {
        return (a < 0) ? INT32_MIN : INT32_MAX;
    }
    return s;
#else
    return mrs_sat_s32((int64_t)a - (int64_t)b);
#endif
}

/** -a, saturated (negating INT32_MIN gives INT32_MAX). */
static inline int32_t mrs_neg_sat_s32(int32_t a)
{
    return mrs_sat_s32(-(int64_t)a);
}

/**
 * Shift a 64-bit value right by `shift` (0..62) bits, round to nearest,
 * ties toward +infinity. `shift == 0` returns x unchanged.
 * |x| must be below 2^62 (true for any 32x32 product).
 */
static inline int64_t mrs_rshift_round_s64(int64_t x, uint32_t shift)
{
    if (shift == 0u) {
        return x;
    }
    return (x + ((int64_t)1 << (shift - 1u))) >> shift;
}

/**
 * sat32(round(p 2^-sh)) for 1 <= sh <= 31 and |p| < 2^63 - 2^31, on the two words of p:
 * q = p + 2^(sh-1); q >> sh fits 32 bits iff hi(q) >> (sh - 1) is 0 or -1, else it saturates to q's sign.
 */
static inline int32_t mrs_round_sat_s32_lt32(int64_t p, uint32_t sh)
{
    const int64_t q = p + (int64_t)((int32_t)1 << (sh - 1u));
    const int32_t qh = (int32_t)(q >> 32);
    const int32_t top = qh >> (sh - 1u);
    if (MRS_UNLIKELY(top != (top >> 31))) { /* top is neither 0 nor -1 (its own sign extension) */
        return (top < 0) ? INT32_MIN : INT32_MAX;
    }
    return (int32_t)(((uint32_t)q >> sh) | ((uint32_t)qh << (32u - sh)));
}

/**
 * (a * b) >> shift with round-to-nearest and saturation to int32_t.
 * With a in Qm and b in Qn the result is in Q(m + n - shift).
 * @param shift 0..62
 */
static inline int32_t mrs_mul_shift_s32(int32_t a, int32_t b, uint32_t shift)
{
    const int64_t p = (int64_t)a * (int64_t)b;
    if (MRS_LIKELY((shift >= 1u) && (shift <= 31u))) {
        return mrs_round_sat_s32_lt32(p, shift); /* the same value, on the product's words */
    }
    return mrs_sat_s32(mrs_rshift_round_s64(p, shift));
}

/** Q31 x Q31 -> Q31, rounded, saturated ((-1) * (-1) gives 1 - 2^-31). */
static inline mrs_q31_t mrs_mul_q31(mrs_q31_t a, mrs_q31_t b)
{
    return mrs_mul_shift_s32(a, b, 31u);
}

/** Q15 x Q15 -> Q15, rounded, saturated. */
static inline mrs_q15_t mrs_mul_q15(mrs_q15_t a, mrs_q15_t b)
{
    return mrs_sat_s16(mrs_sat_s32(mrs_rshift_round_s64((int64_t)a * (int64_t)b, 15u)));
}

/** a << shift (0..31), saturated to int32_t: beyond [INT32_MIN >> shift, INT32_MAX >> shift] the shift
 * saturates, inside it is exact (32-bit compares instead of a 64-bit product). */
static inline int32_t mrs_shl_sat_s32(int32_t a, uint32_t shift)
{
    if (a > (INT32_MAX >> shift)) {
        return INT32_MAX;
    }
    if (a < (INT32_MIN >> shift)) {
        return INT32_MIN;
    }
    return (int32_t)((uint32_t)a << shift);
}

/**
 * a >> shift (0..31) with round-to-nearest, ties toward +infinity: floor(a 2^-s) plus the bit below
 * the cut, which is floor((a + 2^(s-1)) 2^-s) without forming the sum; never overflows.
 */
static inline int32_t mrs_shr_round_s32(int32_t a, uint32_t shift)
{
    if (shift == 0u) {
        return a;
    }
    return (a >> shift) + ((a >> (shift - 1u)) & 1);
}

/** Clamp x to [lo, hi]; requires lo <= hi. */
static inline int32_t mrs_clamp_s32(int32_t x, int32_t lo, int32_t hi)
{
    if (x < lo) {
        return lo;
    }
    if (x > hi) {
        return hi;
    }
    return x;
}

/** |v| as an unsigned magnitude (2^31 for INT32_MIN). */
static inline uint32_t mrs_mag_u32(int32_t v)
{
    return (v < 0) ? (0u - (uint32_t)v) : (uint32_t)v;
}

/** The right shift that brings a magnitude (or an OR of magnitudes) below 2^nbits. */
static inline uint32_t mrs_norm_shift_u32(uint32_t m, uint32_t nbits)
{
    const uint32_t bits = (m == 0u) ? 0u : (32u - (uint32_t)__builtin_clz(m));
    return (bits > nbits) ? (bits - nbits) : 0u;
}

/**
 * trunc(n 2^16 / d) for |n| < 2^23, d != 0, exact: two 8-bit digits of long division on magnitudes
 * (each partial dividend below 2^31); a quotient of 2^23 or more comes back as +-2^23.
 */
static inline int32_t mrs_div_q16(int32_t n, int32_t d)
{
    const uint32_t un = mrs_mag_u32(n);
    const uint32_t ud = mrs_mag_u32(d);
    const uint32_t q1 = (un << 8) / ud;
    uint32_t q = (uint32_t)1 << 23;
    if (q1 < ((uint32_t)1 << 15)) {
        const uint32_t r1 = (un << 8) - (q1 * ud);
        q = (q1 << 8) + ((r1 << 8) / ud);
    }
    return ((n < 0) != (d < 0)) ? -(int32_t)q : (int32_t)q;
}

/**
 * Multiply-accumulate: sat32(acc + round((a * b) >> shift)).
 * The rounded product is added to acc at 64-bit width and saturated once, so
 * an intermediate product beyond the int32_t range does not saturate early.
 * It equals mrs_add_sat_s32(acc, mrs_mul_shift_s32(a, b, shift)) whenever the
 * rounded product fits in int32_t.
 * @param shift 0..62
 */
int32_t mrs_mac_shift_s32(int32_t acc, int32_t a, int32_t b, uint32_t shift);

/**
 * Integer square root: floor(sqrt(x)) for any uint64_t x, exact.
 * One 16-bit root of the top word, one Newton step with a 64/32 division built from two 32/16 digit
 * divisions (no libgcc 64-bit division), and a final correction by squaring; about 80 instructions on
 * Cortex-M4 against ~400 for the bit-by-bit method. Checked against Python's math.isqrt on the shared
 * vectors (tests/vectors/fixed_ops.csv, host and target) and on random values.
 */
uint32_t mrs_isqrt_u64(uint64_t x);

/**
 * Integer square root: floor(sqrt(x)) for any uint32_t x, exact. A seed from a generated table
 * (mrs_tables.h), one Newton step with a 32/32 division and one correction: about 15 instructions on
 * Cortex-M4. Checked like mrs_isqrt_u64.
 */
uint32_t mrs_isqrt_u32(uint32_t x);

/**
 * n / d with C's truncation toward zero, for d != 0 (and not INT64_MIN / -1, which saturates).
 * Equal to the `/` operator; faster on a 32-bit core when |d| < 2^32 (the firmware's divisors are
 * currents and forces in Q15.16): one 32/32 division and a 64/32 step built from two 32/16 digit
 * divisions instead of libgcc's general 64/64 routine. Other divisors use `/`.
 */
int64_t mrs_div_s64(int64_t n, int64_t d);

/**
 * A real multiplier c held as a mantissa and a right shift: c = m * 2^-sh.
 * Designed in Python (mrseat.fw.coefficients) so that |m| is as large as fits in
 * 31 bits, which keeps ~31 significant bits for any magnitude of c.
 */
typedef struct {
    int32_t m;   /**< mantissa, |m| < 2^31 */
    uint32_t sh; /**< right shift, 0..62 */
} mrs_coef_t;

/**
 * x * c with c = m 2^-sh: 32x32->64 product, round to nearest, saturate.
 * The same value as mrs_mul_shift_s32(x, c.m, c.sh) for every input, computed on the product's two
 * 32-bit words so that a 32-bit core needs no 64-bit shift by a variable count:
 * - sh >= 32: round(p 2^-sh) = (hi + 2^(sh-33)) >> (sh - 32), or hi + (lo >> 31) for sh = 32, as the low
 *   word cannot carry into the rounded result; |hi| <= 2^30, so nothing overflows and nothing saturates;
 * - 1 <= sh <= 31 and x 2^(32-sh) fits int32 (|x| < 2^(sh-1), the usual case): x m 2^-sh is the same
 *   rational as (x 2^(32-sh)) m 2^-32, so the result is that product's high word rounded by the low
 *   word's top bit; |result| <= 2^30, nothing saturates;
 * - 1 <= sh <= 31 otherwise: q = p + 2^(sh-1) (|p| <= 2^62: no overflow); q >> sh fits 32 bits iff
 *   hi(q) >> (sh - 1) is 0 or -1, else it saturates to the sign of q.
 */
static inline int32_t mrs_mul_coef(int32_t x, mrs_coef_t c)
{
    if (MRS_LIKELY((c.sh - 1u) < 31u)) {
        const uint32_t k = 32u - c.sh;
        const int32_t xs = (int32_t)((uint32_t)x << k);
        if (MRS_LIKELY((xs >> k) == x)) {
            const int64_t ps = (int64_t)xs * (int64_t)c.m;
            return (int32_t)(ps >> 32) + (int32_t)((uint32_t)ps >> 31);
        }
        return mrs_round_sat_s32_lt32((int64_t)x * (int64_t)c.m, c.sh);
    }
    const int64_t p = (int64_t)x * (int64_t)c.m;
    if (c.sh == 0u) {
        return mrs_sat_s32(p);
    }
    const int32_t hi = (int32_t)(p >> 32);
    const uint32_t t = c.sh - 32u;
    if (t == 0u) {
        return hi + (int32_t)((uint32_t)p >> 31);
    }
    return (hi + ((int32_t)1 << (t - 1u))) >> t;
}

/**
 * x1 * c1 + x2 * c2 for two coefficients that share their shift (c1.sh == c2.sh) and have mantissas
 * |m| < 2^31 (both checked by the caller's configuration): the exact sum of the two 32x32->64 products
 * (|p| <= 2^63 - 2^32), rounded once to
 * nearest (ties toward +infinity) and saturated; on the words of p as in mrs_mul_coef.
 */
static inline int32_t mrs_mul2_coef(int32_t x1, mrs_coef_t c1, int32_t x2, mrs_coef_t c2)
{
    const int64_t p = ((int64_t)x1 * (int64_t)c1.m) + ((int64_t)x2 * (int64_t)c2.m);
    const uint32_t sh = c1.sh;
    if (MRS_LIKELY((sh - 1u) < 31u)) { /* 1 <= sh <= 31, the usual case, tested first */
        return mrs_round_sat_s32_lt32(p, sh);
    }
    if (sh == 0u) {
        return mrs_sat_s32(p);
    }
    const int32_t hi = (int32_t)(p >> 32);
    if (sh == 32u) {
        return mrs_add_sat_s32(hi, (int32_t)((uint32_t)p >> 31));
    }
    const int32_t u = hi >> (sh - 33u); /* floor(p 2^-(sh-1)) */
    return (u >> 1) + (int32_t)((uint32_t)u & 1u);
}

/** a + b, saturated to int64_t. */
static inline int64_t mrs_add_sat_s64(int64_t a, int64_t b)
{
#if defined(MRS_FIXED_BUILTIN_OVERFLOW)
    int64_t s;
    if (__builtin_add_overflow(a, b, &s) != 0) {
        return (a < 0) ? INT64_MIN : INT64_MAX;
    }
    return s;
#else
    if ((b > 0) && (a > INT64_MAX - b)) {
        return INT64_MAX;
    }
    if ((b < 0) && (a < INT64_MIN - b)) {
        return INT64_MIN;
    }
    return a + b;
#endif
}

/** a - b, saturated to int64_t. */
static inline int64_t mrs_sub_sat_s64(int64_t a, int64_t b)
{
#if defined(MRS_FIXED_BUILTIN_OVERFLOW)
    int64_t s;
    if (__builtin_sub_overflow(a, b, &s) != 0) {
        return (a < 0) ? INT64_MIN : INT64_MAX;
    }
    return s;
#else
    if ((b < 0) && (a > INT64_MAX + b)) {
        return INT64_MAX;
    }
    if ((b > 0) && (a < INT64_MIN + b)) {
        return INT64_MIN;
    }
    return a - b;
#endif
}

/**
 * x * 2^-n for n = 1..62 (rounding right shift) or x * 2^(-n) for n = -1..-31
 * (saturating left shift); n = 0 returns x. |x| must be below 2^62 for a
 * right shift (true for any 32x32 product).
 */
static inline int64_t mrs_scale_s64(int64_t x, int32_t n)
{
    if ((n > 0) && (n < 32)) {
        /* the rounded shift on the two words: no 64-bit shift by a variable count on a 32-bit core */
        const uint32_t r = (uint32_t)n;
        const int64_t q = x + (int64_t)((int32_t)1 << (r - 1u));
        const int32_t hi = (int32_t)(q >> 32);
        const uint32_t lo = ((uint32_t)q >> r) | ((uint32_t)hi << (32u - r));
        return ((int64_t)(hi >> r) * ((int64_t)1 << 32)) + (int64_t)lo;
    }
    if (n > 0) {
        return mrs_rshift_round_s64(x, (uint32_t)n);
    }
    if (n < 0) {
        const uint32_t l = (uint32_t)(-n);
        if (x > (INT64_MAX >> l)) {
            return INT64_MAX;
        }
        if (x < (INT64_MIN >> l)) {
            return INT64_MIN;
        }
        return x * ((int64_t)1 << l);
    }
    return x;
}

/** x / 2 rounded to nearest, ties toward +infinity; never overflows. */
static inline int64_t mrs_half_round_s64(int64_t x)
{
    return (x >> 1) + (x & 1);
}

/** The Q31 view of a Q63 value: round(x / 2^32), saturated to int32_t. */
static inline int32_t mrs_hi_s64(int64_t x)
{
    /* (x + 2^31) >> 32 = hi + (lo >> 31): the low word carries iff lo >= 2^31; the sum overflows only
     * within 2^31 of INT64_MAX, where it saturates */
    return mrs_add_sat_s32((int32_t)(x >> 32), (int32_t)((uint32_t)x >> 31));
}

/** Version of this arithmetic's rounding and saturation rules. */
#define MRS_FIXED_ABI_VERSION 1

#ifdef __cplusplus
}
#endif

#endif /* MRS_FIXED_H */

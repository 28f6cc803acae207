"""Integer model of the firmware's saturating fixed-point arithmetic.

Every function here is the bit-exact Python twin of the inline function of the
same name (without the ``mrs_`` prefix) in ``firmware/include/mrs/fixed.h``:

- sums are exact, then saturated to the int32 range; nothing wraps;
- products are exact 32x32->64, shifted right with round-to-nearest, ties
  toward +infinity (add ``2**(shift-1)`` then floor-shift), then saturated;
- left shifts saturate.

Python integers are unbounded and ``>>`` floors, which is exactly the
arithmetic shift the C code relies on, so these functions are the reference
that the vector files in ``tests/vectors/`` are generated from.
"""
from __future__ import annotations

INT32_MIN = -(2**31)
INT32_MAX = 2**31 - 1
INT16_MIN = -(2**15)
INT16_MAX = 2**15 - 1
Q31_ONE = 2**31  # the value 1.0 in Q31 (not representable; max is Q31_ONE - 1)


def sat_s32(x: int) -> int:
    """Saturate an integer to [INT32_MIN, INT32_MAX]."""
    return INT32_MAX if x > INT32_MAX else INT32_MIN if x < INT32_MIN else x


def sat_s16(x: int) -> int:
    """Saturate an integer to [INT16_MIN, INT16_MAX]."""
    return INT16_MAX if x > INT16_MAX else INT16_MIN if x < INT16_MIN else x


def add_sat_s32(a: int, b: int) -> int:
    """a + b saturated to int32 (``mrs_add_sat_s32``; QADD on the M4)."""
    return sat_s32(a + b)


def sub_sat_s32(a: int, b: int) -> int:
    """a - b saturated to int32 (``mrs_sub_sat_s32``; QSUB on the M4)."""
    return sat_s32(a - b)


def neg_sat_s32(a: int) -> int:
    """-a saturated to int32 (INT32_MIN -> INT32_MAX)."""
    return sat_s32(-a)


def rshift_round_s64(x: int, shift: int) -> int:
    """Round-to-nearest (ties toward +inf) right shift; ``shift`` 0..62."""
    if shift == 0:
        return x
    return (x + (1 << (shift - 1))) >> shift


def mul_shift_s32(a: int, b: int, shift: int) -> int:
    """``sat32(round((a*b) >> shift))``: Qm x Qn -> Q(m+n-shift)."""
    return sat_s32(rshift_round_s64(a * b, shift))


def mul_q31(a: int, b: int) -> int:
    """Q31 x Q31 -> Q31: round(a b / 2^31), saturated."""
    return mul_shift_s32(a, b, 31)


def mul_q15(a: int, b: int) -> int:
    """Q15 x Q15 -> Q15 in int32 arithmetic: round(a b / 2^15), saturated."""
    return sat_s16(sat_s32(rshift_round_s64(a * b, 15)))


def shl_sat_s32(a: int, shift: int) -> int:
    """a * 2^shift saturated to int32."""
    return sat_s32(a << shift)


def shr_round_s32(a: int, shift: int) -> int:
    """a / 2^shift rounded to nearest (ties toward +inf); ``shift`` 0..31."""
    return sat_s32(rshift_round_s64(a, shift))


def clamp_s32(x: int, lo: int, hi: int) -> int:
    """x clamped to [lo, hi]."""
    return lo if x < lo else hi if x > hi else x


def mac_shift_s32(acc: int, a: int, b: int, shift: int) -> int:
    """``sat32(acc + round((a*b) >> shift))``, one saturation at the end."""
    return sat_s32(acc + rshift_round_s64(a * b, shift))


def to_fixed(value: float, frac_bits: int) -> int:
    """Quantise a float to a saturated int32 with ``frac_bits`` fraction bits.

    Rounds to nearest (ties away from zero, as ``round`` of a float would not
    guarantee); used only for coefficient design, never in the bit-exact path.
    """
    scaled = value * (1 << frac_bits)
    q = int(scaled + 0.5) if scaled >= 0 else -int(-scaled + 0.5)
    return sat_s32(q)


def from_fixed(q: int, frac_bits: int) -> float:
    """The real value of an integer with ``frac_bits`` fraction bits."""
    return q / float(1 << frac_bits)


INT64_MIN = -(2**63)
INT64_MAX = 2**63 - 1


def sat_s64(x: int) -> int:
    """Saturate an integer to [INT64_MIN, INT64_MAX]."""
    return INT64_MAX if x > INT64_MAX else INT64_MIN if x < INT64_MIN else x


def add_sat_s64(a: int, b: int) -> int:
    """a + b saturated to int64."""
    return sat_s64(a + b)


def sub_sat_s64(a: int, b: int) -> int:
    """a - b saturated to int64."""
    return sat_s64(a - b)


def scale_s64(x: int, n: int) -> int:
    """x * 2^-n: rounding right shift for n > 0, saturating left shift for n < 0."""
    if n > 0:
        return rshift_round_s64(x, n)
    if n < 0:
        return sat_s64(x << (-n))
    return x


def hi_s64(x: int) -> int:
    """round(x / 2^32) saturated to int32 (the Q31 view of a Q63 value)."""
    if x > INT64_MAX - (1 << 31):
        return INT32_MAX
    return sat_s32((x + (1 << 31)) >> 32)


def half_round_s64(x: int) -> int:
    """x / 2 rounded to nearest, ties toward +inf (``(x >> 1) + (x & 1)``)."""
    return (x >> 1) + (x & 1)

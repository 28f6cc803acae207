"""Emit the C source of the cffi extension ``mrseat._firmware`` (API mode).

Run by CMake at build time with the build environment's Python, so it imports
nothing but cffi. The declarations below mirror the public headers in
``firmware/include/mrs/``; this is the only place they are repeated, and cffi
checks them against the real headers when the extension compiles.

Usage: python _ffi_build.py OUTPUT.c
"""
import sys

import cffi

CDEF = r"""
typedef int32_t mrs_q31_t;
typedef int16_t mrs_q15_t;
#define MRS_Q31_FRAC_BITS ...
#define MRS_Q15_FRAC_BITS ...
#define MRS_FIXED_ABI_VERSION ...

int32_t mrs_sat_s32(int64_t x);
int16_t mrs_sat_s16(int32_t x);
int32_t mrs_add_sat_s32(int32_t a, int32_t b);
int32_t mrs_sub_sat_s32(int32_t a, int32_t b);
int32_t mrs_neg_sat_s32(int32_t a);
int64_t mrs_rshift_round_s64(int64_t x, uint32_t shift);
int32_t mrs_mul_shift_s32(int32_t a, int32_t b, uint32_t shift);
mrs_q31_t mrs_mul_q31(mrs_q31_t a, mrs_q31_t b);
mrs_q15_t mrs_mul_q15(mrs_q15_t a, mrs_q15_t b);
int32_t mrs_shl_sat_s32(int32_t a, uint32_t shift);
int32_t mrs_shr_round_s32(int32_t a, uint32_t shift);
int32_t mrs_clamp_s32(int32_t x, int32_t lo, int32_t hi);
int32_t mrs_mac_shift_s32(int32_t acc, int32_t a, int32_t b, uint32_t shift);
"""

SOURCE = r"""
#include "mrs/fixed.h"
"""


def build_ffi() -> cffi.FFI:
    ffi = cffi.FFI()
    ffi.cdef(CDEF)
    ffi.set_source("mrseat._firmware", SOURCE)
    return ffi


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: _ffi_build.py OUTPUT.c")
    build_ffi().emit_c_code(sys.argv[1])

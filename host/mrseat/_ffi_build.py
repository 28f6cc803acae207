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

typedef struct { int32_t m; uint32_t sh; } mrs_coef_t;
int32_t mrs_mul_coef(int32_t x, mrs_coef_t c);
int64_t mrs_add_sat_s64(int64_t a, int64_t b);
int64_t mrs_sub_sat_s64(int64_t a, int64_t b);
int64_t mrs_scale_s64(int64_t x, int32_t n);
int64_t mrs_half_round_s64(int64_t x);
int32_t mrs_hi_s64(int64_t x);

/* formats.h */
#define MRS_POS_FRAC_BITS ...
#define MRS_VEL_FRAC_BITS ...
#define MRS_ACC_FRAC_BITS ...
#define MRS_FORCE_FRAC_BITS ...
#define MRS_CUR_FRAC_BITS ...
#define MRS_STATE_FRAC_BITS ...
#define MRS_V0_FRAC_BITS ...

/* adrc.h */
typedef struct {
    mrs_coef_t l1; mrs_coef_t l2; mrs_coef_t l3; mrs_coef_t kp; mrs_coef_t kd;
    mrs_coef_t u_to_force; mrs_coef_t force_to_u; int32_t f_max;
} mrs_adrc_coeffs_t;
typedef struct { int64_t xi1; int64_t xi2; int64_t xi3; bool started; } mrs_adrc_t;
void mrs_adrc_reset(mrs_adrc_t *s);
int32_t mrs_adrc_update(mrs_adrc_t *s, const mrs_adrc_coeffs_t *c, int32_t y, int32_t r);
void mrs_adrc_predict(mrs_adrc_t *s, const mrs_adrc_coeffs_t *c, int32_t f_applied);

/* absmotion.h */
typedef struct { mrs_coef_t e; mrs_coef_t g_a; mrs_coef_t g_v; } mrs_absmotion_coeffs_t;
typedef struct { int32_t v0; int32_t vs; int32_t zs; } mrs_absmotion_t;
void mrs_absmotion_reset(mrs_absmotion_t *s);
void mrs_absmotion_update(mrs_absmotion_t *s, const mrs_absmotion_coeffs_t *c, int32_t v_rel, int32_t a_floor);

/* pid.h */
typedef struct {
    mrs_coef_t c_p; mrs_coef_t c_i; mrs_coef_t c_d; mrs_coef_t c_filt; mrs_coef_t c_aw; int32_t f_max;
} mrs_pid_coeffs_t;
typedef struct { int32_t f_i; int32_t dq; int32_t y_prev; int32_t f_cmd; int32_t y; bool started; } mrs_pid_t;
void mrs_pid_reset(mrs_pid_t *s);
int32_t mrs_pid_update(mrs_pid_t *s, const mrs_pid_coeffs_t *c, int32_t y);
void mrs_pid_commit(mrs_pid_t *s, const mrs_pid_coeffs_t *c, int32_t f_applied);

/* port/host/batch.h */
void mrs_adrc_run(mrs_adrc_t *s, const mrs_adrc_coeffs_t *c, const int32_t *y, const int32_t *r,
                  const int32_t *f_applied, size_t n, int32_t *f_out, int64_t *xi_out);
void mrs_pid_run(mrs_pid_t *s, const mrs_pid_coeffs_t *c, const int32_t *y, const int32_t *f_applied,
                 size_t n, int32_t *f_out, int32_t *st_out);
void mrs_absmotion_run(mrs_absmotion_t *s, const mrs_absmotion_coeffs_t *c, const int32_t *v_rel,
                       const int32_t *a_floor, size_t n, int32_t *st_out);
"""

SOURCE = r"""
#include "mrs/fixed.h"
#include "mrs/formats.h"
#include "mrs/adrc.h"
#include "mrs/absmotion.h"
#include "mrs/pid.h"
#include "batch.h"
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

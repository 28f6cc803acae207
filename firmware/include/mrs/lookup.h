/**
 * @file lookup.h
 * @brief The lookup-compiled ANFIS inverse: a table of the loop-trained network over the envelope inputs.
 *
 * `mrseat anfis compile --form lookup` samples the network trained in the loop (mrseat.training.loop) on a
 * regular grid over its two inputs and writes the table (firmware/generated/mrs_anfis_lookup.c). At the
 * present motion the damper's force is the quadratic F(I) = a I^2 + b I + c of damper.h; with
 * A = a I_max^2, B = b I_max the inputs are
 *
 *     u   = (F_desired - c) / (A + B)     where in the envelope the demand lies (0: the 0 A end, 1: I_max)
 *     rho = A / (A + B)                   the envelope's curvature
 *
 * with A + B = F(I_max) - c (the range's f_imax, formed once by mrs_damper_range) and A = (A + B) - B
 *
 * each clipped to the table's range; the output is s = I / I_max by bilinear interpolation, I = s I_max.
 * Only demands strictly inside the envelope come here: the controller gives the range's ends their
 * currents first (controller.c), as the analytic inverse does.
 *
 * Scaling and overflow: F, a, b, c Q15.16 (N, N/A, N/A^2), I Q15.16 A; B is a rounded product. Both
 * quotients share one reciprocal: the span A + B normalised to 16 bits (d, 2^15 <= |d| < 2^16 unless
 * the span is smaller), r = floor((2^31 - 1) / |d|) by one 32-bit division (relative error below
 * 2^-15), each numerator shifted alike and clamped to +-2|d| (u) or +-4|d| (rho), both beyond the
 * table's range, so that the product with r fits 64 bits and its top gives the Q16 quotient; grid
 * positions Q16 by one 32x32->64 product with the scale (|x - lo| < 2^18, scale < 2^31); the table holds s in Q0.16 (0..65535); the interpolation uses 15-bit
 * fractions so every product fits 32 bits, and s I_max lies in [0, I_max] without a clamp.
 */
#ifndef MRS_LOOKUP_H
#define MRS_LOOKUP_H

#include <stdint.h>

#include "mrs/damper.h"
#include "mrs/fixed.h"

/** The mrs_lookup_t layout below: generated tables (mrs_anfis_lookup.h, MRS_ANFIS_LOOKUP_FORMAT) must match it. */
#define MRS_LOOKUP_LAYOUT 2

#ifdef __cplusplus
extern "C" {
#endif

/** A compiled lookup inverse (const; generated). */
typedef struct {
    uint16_t n_u;        /**< grid points along u, >= 2 */
    uint16_t n_rho;      /**< grid points along rho, >= 2 */
    int32_t u_lo;        /**< u at the first point, Q16 */
    int32_t u_hi;        /**< u at the last point, Q16 */
    int32_t rho_lo;      /**< rho at the first point, Q16 */
    int32_t rho_hi;      /**< rho at the last point, Q16 */
    int32_t u_scale;     /**< (n_u - 1) / (u_hi - u_lo), Q16: Q16 u -> Q16 grid position */
    int32_t rho_scale;   /**< (n_rho - 1) / (rho_hi - rho_lo), Q16: Q16 rho -> Q16 grid position */
    const uint16_t *s;   /**< [n_rho * n_u] s = I / I_max in Q0.16, row-major in rho */
} mrs_lookup_t;

/**
 * The current (Q15.16 A, in [0, i_max]) for a desired force inside the envelope of the motion q, whose
 * force at i_max is f_imax (mrs_damper_range_t.f_imax).
 */
int32_t mrs_lookup_inverse(const mrs_lookup_t *t, const mrs_damper_quad_t *q, int32_t f_imax, int32_t i_max,
                           int32_t f_desired);

#ifdef __cplusplus
}
#endif

#endif /* MRS_LOOKUP_H */

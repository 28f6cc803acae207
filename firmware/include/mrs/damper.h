/**
 * @file damper.h
 * @brief Bouc-Wen damper model in fixed point: force envelope, semi-active limiter, analytic inverse.
 *
 * At the present motion (deflection x, velocity v, hysteresis zeta) the paper's
 * Eq. (1) with Table 2's quadratic c0(I) and alpha(I) is a quadratic in the
 * coil current:
 *
 *     F(I) = a I^2 + b I + c,   a = c0_2 v + alpha_2 z_sat zeta,
 *                               b = c0_1 v + alpha_1 z_sat zeta,
 *                               c = c0_0 v + alpha_0 z_sat zeta + k0 (x - x0)
 *
 * mrs_damper_motion() forms (a, b, c); the envelope is F over I in [0, I_max]
 * (its ends and, inside, the vertex); the limiter makes a demand dissipative
 * (F v > 0, else 0) and clips it to the envelope; the analytic inverse solves
 * F(I) = F_desired on the monotone stretch between the currents of the range's
 * two ends (an end of [0, I_max] and the other end or the vertex), where F_desired
 * is reached once; a force at or beyond an end gets that end's current.
 *
 * Scaling and overflow: x Q7.24 m, v Q11.20 m/s, zeta Q2.30, forces and
 * a, b, c Q15.16 (N, N/A, N/A^2), currents Q15.16 A. a, b, c are clamped to
 * +-2^30 (16 kN, far beyond any damper force).
 * No 64-bit division and no 64-bit root. The vertex shifts a and b right by a
 * common amount so that the larger keeps 14 significant bits; b / 2a is then a
 * 32-bit division. The inverse shifts a, b and k = c - F_desired so that the
 * largest keeps 20 bits: b^2 - 4ak fits 64 bits, its root comes from mrs_isqrt_u32
 * of its top 31 bits (16 bits of root), and each quotient n 2^16 / d is exact by two
 * 8-bit digits of long division. Of the two roots it takes the one whose slope
 * 2 a I + b has the stretch's sign (one division, no cancellation), clamped to the
 * stretch. Against the float model on 20 000 random motions: below 0.05 N of force
 * error, 0.007 N typical (half a current LSB times dF/dI), tests/test_fw_controller.py.
 * Shifting a negative value right rounds toward -infinity (fixed.h).
 */
#ifndef MRS_DAMPER_H
#define MRS_DAMPER_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Damper model coefficients (mrseat.fw.coefficients.damper_coeffs). */
typedef struct {
    mrs_coef_t c0_v[3];    /**< c0_k [N s/mm] * 1000: Q11.20 m/s -> Q15.16 N/A^k; shift = alpha_z[k]'s */
    mrs_coef_t alpha_z[3]; /**< alpha_k [N/mm] * z_sat [mm]: Q2.30 zeta -> Q15.16 N/A^k */
    mrs_coef_t k0_x;       /**< k0 [N/mm] * 1000: Q7.24 m -> Q15.16 N */
    int32_t k0_x0;         /**< k0 * x0, Q15.16 N */
    int32_t i_max;         /**< largest current, Q15.16 A */
} mrs_damper_coeffs_t;

/** The damper force as a quadratic in the current at the present motion. */
typedef struct {
    int32_t a; /**< Q15.16 N/A^2 */
    int32_t b; /**< Q15.16 N/A */
    int32_t c; /**< Q15.16 N (the force at 0 A) */
} mrs_damper_quad_t;

/** The coefficients are usable: each c0_v[k] has the shift of alpha_z[k] (one rounding per term), i_max > 0. */
bool mrs_damper_coeffs_ok(const mrs_damper_coeffs_t *c);

/**
 * Form F(I) at deflection x (Q7.24 m), velocity v (Q11.20 m/s), hysteresis zeta (Q2.30): each of a, b and
 * the motion part of c is c0_k v + alpha_k z_sat zeta, the two products summed exactly and rounded once
 * (mrs_mul2_coef).
 */
mrs_damper_quad_t mrs_damper_motion(const mrs_damper_coeffs_t *c, int32_t x, int32_t v, int32_t zeta);

/** F(I) in Q15.16 N for a current in Q15.16 A. */
int32_t mrs_damper_force(const mrs_damper_quad_t *q, int32_t current);

/** The force range over I in [0, i_max] and where it is reached. */
typedef struct {
    int32_t lo;   /**< smallest force, Q15.16 N */
    int32_t hi;   /**< largest force, Q15.16 N */
    int32_t i_lo; /**< the smallest current giving lo, Q15.16 A */
    int32_t i_hi; /**< the smallest current giving hi, Q15.16 A */
    int32_t f_imax; /**< the force at i_max, Q15.16 N (the envelope's I_max end; the lookup inverse's span) */
} mrs_damper_range_t;

/** The range: the ends of [0, i_max] and, inside, the vertex. */
void mrs_damper_range(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, mrs_damper_range_t *r);

/** The semi-active limiter on a range: the dissipative demand (F v > 0, else 0) clamped to [lo, hi]. */
int32_t mrs_damper_clip(const mrs_damper_range_t *r, int32_t v, int32_t f_demand);

/**
 * The inverse with the range known (the controller's path): a force at or beyond an end of the range (the
 * limiter clipped) gets that end's current, exactly; one inside is solved on the monotone stretch between
 * the two ends' currents. Q15.16 A in [0, i_max].
 */
int32_t mrs_damper_inverse_in(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, const mrs_damper_range_t *r,
                              int32_t f_desired);

/** Smallest and largest force over I in [0, i_max], Q15.16 N. */
void mrs_damper_envelope(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, int32_t *lo, int32_t *hi);

/** Semi-active limiter: the achievable, dissipative force nearest to the demand (Q15.16 N). */
int32_t mrs_damper_limit(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, int32_t v, int32_t f_demand);

/**
 * Analytic inverse: the current (Q15.16 A, in [0, i_max]) that makes F(I) = f_desired, or for a force
 * outside the range the current of the nearer end (mrs_damper_range, then mrs_damper_inverse_in).
 */
int32_t mrs_damper_inverse(const mrs_damper_coeffs_t *c, const mrs_damper_quad_t *q, int32_t f_desired);

#ifdef __cplusplus
}
#endif

#endif /* MRS_DAMPER_H */

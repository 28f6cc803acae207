/**
 * @file sky.h
 * @brief The adaptive skyhook: skyhook damping that follows the floor's severity and the operator, with an
 *        end zone that keeps the seat off its stops (issue 26).
 *
 *     s = e s + (1 - e) x^2                     the deflection's running mean square (the floor's severity)
 *     k = #{ j : s >= edge_j }                  its band, 0..n_edges
 *     F = -(f_x x + f_v v + f_v0 v0)_k          skyhook (f_v = f_v0 = -c_sky: F = c_sky vs), the band's gains
 *       + sgn(x) g_end max(0, v_o^2 - 2 a_end d)    while v_o = v sgn(x) > 0, d = x_stop - |x| (the end zone)
 *     F = w F                                   w = w0 + w1 W: the suspended mass over the gains' reference
 *                                               mass, from the weight adjustment's setting W [kg]
 *
 * with x the deflection, v the relative velocity and v0 the floor velocity (absmotion.h). The semi-active
 * limiter then lets through only what is dissipative: the end zone's force acts while the seat moves
 * toward the stop, and the end zone only brakes: it asks for force only when the seat could not stop before
 * x_stop at the deceleration a_end, and that force grows from 0 (no step where it starts). The gains come from mrseat.fw.coefficients.sky_coeffs, the law is mrseat's "sky-adapt"
 * (mrseat.controllers.comfort.ComfortLaw with skyhook gains and an Adaptation); it needs neither the seat
 * accelerometer nor the body model, which is what makes it cheaper than comfort.h's law.
 *
 * Scaling and overflow: x Q7.24 m, v Q11.20 m/s, v0 Q4.27 m/s, the result Q15.16 N. s is kept as m^2 2^38
 * (x^2 of Q7.24 is 2^48: shifted right 10, rounded and saturated: |x| < 2^-4 m = 62.5 mm gives s < 2^30, beyond it
 * s saturates, which only keeps the top band); e enters as
 * sev_a = 1 - e, Q0.31, the update rounded once to nearest. Each band's mantissas have at most 28 bits
 * (mrs_sky_coeffs_ok): the 64-bit sum of three 32x28-bit products cannot wrap; it is rounded once with the
 * band's shift in [1, 31] and saturated. The end zone: v_o^2 is Q.40 m^2/s^2 and d na2_end Q.40
 * too (na2_end = -2 a_end Q.16 m/s^2, |.| below 2^28, checked): the 64-bit sum cannot wrap; it is rounded to
 * Q.20 and saturated, then mrs_mul_coef (rounded, saturated), the sum saturating; w is Q2.29 (in [0, 4)), the scaled force rounded and saturated, then
 * clamped to +-f_max.
 */
#ifndef MRS_SKY_H
#define MRS_SKY_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Severity bands: band 0 and one more per edge. */
#define MRS_SKY_BANDS 4u

/** One band's gains: the force sum of one shift. */
typedef struct {
    int32_t f_x;   /**< g_x [N/m]: Q7.24 m -> Q15.16 N */
    int32_t f_v;   /**< g_v [N s/m]: Q11.20 m/s -> Q15.16 N */
    int32_t f_v0;  /**< g_v0 [N s/m]: Q4.27 m/s -> Q15.16 N */
    uint32_t f_sh; /**< the sum's shift, 1..31 */
} mrs_sky_gains_t;

/** Coefficients (mrseat.fw.coefficients.sky_coeffs; const-able). */
typedef struct {
    mrs_sky_gains_t band[MRS_SKY_BANDS]; /**< band 0, then 1..n_edges */
    uint32_t n_edges;                    /**< severity edges in use, 0..3 */
    int32_t sev_a;                       /**< 1 - e^(-T / t_sev), Q0.31, in [0, 2^31) */
    int32_t sev_edge[MRS_SKY_BANDS - 1u]; /**< band edges, deflection mean square m^2 2^38, ascending */
    int32_t x_stop;                      /**< where the end zone stops the seat, Q7.24 m, >= 0 */
    int32_t na2_end;                     /**< minus twice the deceleration the end zone allows, Q15.16 m/s^2, in (-2^28, 0] */
    mrs_coef_t g_end;                    /**< the braking gain: Q11.20 m^2/s^2 -> Q15.16 N; 0: no end zone */
    int32_t w0;                          /**< mass scale at W = 0 kg, Q2.29 */
    int32_t w1;                          /**< mass scale per kg of the weight setting, Q2.29 */
    uint32_t w_default;                  /**< the weight setting [kg] until one arrives */
    int32_t f_max;                       /**< demand limit, Q15.16 N, > 0 */
} mrs_sky_coeffs_t;

/** State. */
typedef struct {
    int32_t sev;   /**< the deflection's running mean square, m^2 2^38 */
    int32_t scale; /**< the mass scale in use, Q2.29 */
} mrs_sky_t;

/** The coefficients are usable: mantissas below 2^28, shifts in [1, 31], edges ascending and positive, the
 * end zone's x_stop >= 0 and na2_end in (-2^28, 0], the mass scale over the weight range 0..255 kg in [0, 4), f_max > 0. */
bool mrs_sky_coeffs_ok(const mrs_sky_coeffs_t *c);

/** Severity to 0, the mass scale of the default weight setting. */
void mrs_sky_reset(mrs_sky_t *s, const mrs_sky_coeffs_t *c);

/** A weight setting [kg] (from the seat's weight adjustment): the mass scale from now on. */
void mrs_sky_weight(mrs_sky_t *s, const mrs_sky_coeffs_t *c, uint32_t weight_kg);

/**
 * The force demand of one sample (Q15.16 N).
 * @param x deflection, Q7.24 m
 * @param v relative velocity, Q11.20 m/s
 * @param v0 floor velocity estimate, Q4.27 m/s
 */
int32_t mrs_sky_update(mrs_sky_t *s, const mrs_sky_coeffs_t *c, int32_t x, int32_t v, int32_t v0);

#ifdef __cplusplus
}
#endif

#endif /* MRS_SKY_H */

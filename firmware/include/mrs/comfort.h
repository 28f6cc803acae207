/**
 * @file comfort.h
 * @brief The comfort law: a linear feedback on the seat state rebuilt from what a seat measures.
 *
 *     b = ms a_seat + ks x + F_model            force of the operator's body on the seat [N]
 *     q = e_q q + (1 - e_q) b / k1              operator compression z1 - zs [m] (b = k1 q + c1 q',
 *                                               exactly discretised with b held over the period)
 *     F = -(g_x x + g_v v + g_q q + g_b b + g_v0 v0 + g_a0 a_floor)
 *
 * with x the deflection, v the relative velocity, v0 the floor velocity (absmotion.h), F_model the
 * damper's own model force at the present motion and the modelled fluid current (damper.h, the
 * driver model of driver.h). The gains come from mrseat.fw.coefficients.comfort_coeffs: the LQR of the
 * clipped-optimal design on that state (mrseat.controllers.comfort, the "lqg" law), or skyhook /
 * hybrid as special cases (g_v = g_v0 = -c_sky, the others 0). No load cell is needed; the seat
 * accelerometer comes every period in the SENSOR frame.
 *
 * b is folded into both sums (its three terms distributed over their coefficients), so each of the two
 * updates is one dot product of the inputs with coefficients of one shared shift:
 *
 *     q = round((q_q q + q_as a_seat + q_x x + q_fm F_model) 2^-q_sh)
 *     F = -round((f_x x + f_v v + f_q q + f_as a_seat + f_fm F_model + f_v0 v0 + f_a0 a_floor) 2^-f_sh)
 *
 * Scaling and overflow: x Q7.24 m, v Q11.20 m/s, a_seat and a_floor Q15.16 m/s^2, v0 Q4.27 m/s,
 * F_model and the result Q15.16 N, q Q7.24 m. The mantissas have at most 28 bits (|m| < 2^28,
 * mrs_comfort_coeffs_ok), so the 64-bit sum of seven 32x28-bit products cannot wrap for any inputs; each
 * sum is rounded once to nearest (ties toward +infinity) with a shift in [1, 31] and saturated; the
 * result is clamped to +-f_max. On Cortex-M4 each term is one SMLAL.
 */
#ifndef MRS_COMFORT_H
#define MRS_COMFORT_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Comfort-law coefficients (mrseat.fw.coefficients.comfort_coeffs): two dot products, each of one shift. */
typedef struct {
    int32_t q_q;   /**< e_q: Q7.24 m -> Q7.24 m */
    int32_t q_as;  /**< (1 - e_q) ms / k1: Q15.16 m/s^2 -> Q7.24 m */
    int32_t q_x;   /**< (1 - e_q) ks / k1: Q7.24 m -> Q7.24 m */
    int32_t q_fm;  /**< (1 - e_q) / k1: Q15.16 N -> Q7.24 m */
    uint32_t q_sh; /**< the shift of the q sum, 1..31 */
    int32_t f_x;   /**< g_x + g_b ks [N/m]: Q7.24 m -> Q15.16 N */
    int32_t f_v;   /**< g_v [N s/m]: Q11.20 m/s -> Q15.16 N */
    int32_t f_q;   /**< g_q [N/m]: Q7.24 m -> Q15.16 N */
    int32_t f_as;  /**< g_b ms [kg]: Q15.16 m/s^2 -> Q15.16 N */
    int32_t f_fm;  /**< g_b [-]: Q15.16 N -> Q15.16 N */
    int32_t f_v0;  /**< g_v0 [N s/m]: Q4.27 m/s -> Q15.16 N */
    int32_t f_a0;  /**< g_a0 [N s^2/m]: Q15.16 m/s^2 -> Q15.16 N */
    uint32_t f_sh; /**< the shift of the force sum, 1..31 */
    int32_t f_max; /**< demand limit, Q15.16 N, > 0 */
} mrs_comfort_coeffs_t;

/** Comfort-law state. */
typedef struct {
    int32_t q; /**< operator compression z1 - zs, Q7.24 m */
} mrs_comfort_t;

/** The coefficients are usable: mantissas below 2^28 in magnitude, shifts in [1, 31], f_max > 0. */
bool mrs_comfort_coeffs_ok(const mrs_comfort_coeffs_t *c);

void mrs_comfort_reset(mrs_comfort_t *s);

/**
 * The force demand of one sample (Q15.16 N).
 * @param x deflection, Q7.24 m
 * @param v relative velocity, Q11.20 m/s
 * @param a_seat seat acceleration, Q15.16 m/s^2
 * @param a_floor floor acceleration, Q15.16 m/s^2
 * @param v0 floor velocity estimate, Q4.27 m/s
 * @param f_model the damper's model force now, Q15.16 N
 */
int32_t mrs_comfort_update(mrs_comfort_t *s, const mrs_comfort_coeffs_t *c, int32_t x, int32_t v, int32_t a_seat,
                           int32_t a_floor, int32_t v0, int32_t f_model);

#ifdef __cplusplus
}
#endif

#endif /* MRS_COMFORT_H */

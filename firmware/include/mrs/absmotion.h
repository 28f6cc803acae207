/**
 * @file absmotion.h
 * @brief Absolute seat velocity and displacement from the floor accelerometer.
 *
 * vs = v_rel + v0, v0 a leaky integral of the cab-floor acceleration, zs a
 * leaky integral of vs, both 1/(s + wb) with wb = 2 pi f_corner, exactly
 * discretised (e = exp(-wb T), g = (1 - e)/wb). Per sample, in this order:
 *
 *     v0 = e v0 + g a_floor;  zs = e zs + g vs(previous);  vs = v_rel + v0
 *
 * The floor accelerometer does not see the damper's force, so the estimate
 * cannot feed the damper back into itself (see mrseat/controllers/estimators.py).
 *
 * Scaling and overflow: v0 and vs Q4.27 m/s (+-16 m/s: the paper's white base
 * velocity peaks near 4 m/s at 2 kHz, and twice that on a class D road), zs
 * Q0.31 m (+-1 m); inputs v_rel Q11.20 m/s (shifted left 7 with saturation) and a_floor
 * Q15.16 m/s^2. e, g_a and g_v share one shift, so each leaky integral is the exact sum of its two
 * 32x32->64 products rounded once and saturated (mrs_mul2_coef); vs's sum saturates.
 */
#ifndef MRS_ABSMOTION_H
#define MRS_ABSMOTION_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Estimator coefficients (designed by mrseat.fw.coefficients). */
typedef struct {
    mrs_coef_t e;    /**< exp(-wb T) [-]; the shift of g_a and g_v */
    mrs_coef_t g_a;  /**< (1-e)/wb: Q15.16 m/s^2 -> Q4.27 m/s */
    mrs_coef_t g_v;  /**< (1-e)/wb: Q4.27 m/s -> Q0.31 m */
} mrs_absmotion_coeffs_t;

/** Estimator state. */
typedef struct {
    int32_t v0; /**< base velocity estimate, Q4.27 m/s */
    int32_t vs; /**< seat absolute velocity estimate, Q4.27 m/s */
    int32_t zs; /**< seat absolute displacement estimate (high-passed), Q0.31 m */
} mrs_absmotion_t;

/** The coefficients are usable: e, g_a and g_v have one shift (mrseat.fw.coefficients.coef_group). */
bool mrs_absmotion_coeffs_ok(const mrs_absmotion_coeffs_t *c);

void mrs_absmotion_reset(mrs_absmotion_t *s);

/**
 * One sample.
 * @param v_rel relative velocity, Q11.20 m/s
 * @param a_floor floor acceleration, Q15.16 m/s^2
 */
void mrs_absmotion_update(mrs_absmotion_t *s, const mrs_absmotion_coeffs_t *c, int32_t v_rel, int32_t a_floor);

#ifdef __cplusplus
}
#endif

#endif /* MRS_ABSMOTION_H */

/**
 * @file hysteresis.h
 * @brief Bouc-Wen hysteresis observer (n = 1) on the measured deflection.
 *
 * The hysteresis state z of paper Eq. (1) depends on the path of x only, so
 * running its equation on the measured deflection observes it. With n = 1,
 * dz/dx = A - k z on each side of z = 0 (k = gamma + beta moving with the sign
 * of z, gamma - beta against it): the update over a sample's increment is the
 * exact exponential solution, split where z crosses zero. The state is held
 * normalised, zeta = z / z_sat with z_sat = A / (gamma + beta), so the Coulomb
 * force is alpha(I) z_sat zeta.
 *
 * With s = sgn(dx), u = |dx|:
 *   moving with zeta:  zeta = s + (zeta - s) exp(-k_with u)
 *   moving against:    zero is reached after u0 with k_against u0 = L = ln(1 + |zeta| / rho),
 *                      rho = k_with / k_against; if k_against u < L:
 *                      zeta = s rho + (zeta - s rho) exp(-k_against u),
 *                      else zeta = s (1 - exp(-k_with (u - u0))), k_with (u - u0) = rho (k_against u - L)
 *                      (one exponential either way; the log decides).
 *
 * A play of width p (coefficient `play`, 0 for none) acts on the deflection first: the observer's
 * x is x_p = clamp(x_p, x - p, x + p), so a reversal smaller than p (a noisy or quantised sensor
 * dithering by a few steps) moves nothing; p = 0 is the plain observer, the same values.
 *
 * Scaling and overflow: x Q7.24 m; zeta Q2.30; exponents Q7.24 (mrs_exp_neg_q30);
 * intermediate differences in 64 bits; results saturated. Requires gamma > beta.
 */
#ifndef MRS_HYSTERESIS_H
#define MRS_HYSTERESIS_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Observer coefficients (mrseat.fw.coefficients.hysteresis_coeffs). */
typedef struct {
    mrs_coef_t k_with;    /**< (gamma + beta) [1/m]: Q7.24 m -> Q7.24 exponent */
    mrs_coef_t k_against; /**< (gamma - beta) [1/m]: Q7.24 m -> Q7.24 exponent */
    int32_t rho;          /**< k_with / k_against, Q2.30, in (0, 2) */
    mrs_coef_t inv_rho;   /**< 1 / rho [-] */
    int32_t play;         /**< play of the deflection, Q7.24 m, >= 0 (0: none) */
} mrs_hyst_coeffs_t;

/** Observer state. */
typedef struct {
    int32_t zeta;   /**< z / z_sat, Q2.30 */
    int32_t x_prev; /**< last deflection after the play, Q7.24 m */
    bool started;
} mrs_hyst_t;

void mrs_hyst_reset(mrs_hyst_t *s);

/** Advance with a new deflection sample (Q7.24 m); returns zeta (Q2.30). */
int32_t mrs_hyst_update(mrs_hyst_t *s, const mrs_hyst_coeffs_t *c, int32_t x);

#ifdef __cplusplus
}
#endif

#endif /* MRS_HYSTERESIS_H */

/**
 * @file adrc.h
 * @brief Linear ADRC: ZOH-discrete current extended-state observer + PD, in fixed point.
 *
 * Plant model y'' = f + b0 u, y the absolute seat displacement [m], u the
 * active force on the seat [kN]; the damper force demand is F = -1000 u [N].
 * Discretisation as DOMAIN.md section 5 recommends (Herbst): a *current*
 * observer (the correction uses y(k) before u(k) is computed), time-scaled
 * states xi1 = y, xi2 = T y', xi3 = T^2 f (all lengths, one format), dimensionless
 * gains with beta = exp(-w0 T):
 *
 *     l1 = 1 - beta^3, l2 = 1.5 (1 - beta)^2 (1 + beta), l3 = (1 - beta)^3
 *
 * Split API, so that the work between a sensor sample and the command is short:
 *
 *     F = mrs_adrc_update(&s, &c, y, r);   // after the sample: correct + control law
 *     ... limiter, inverse, output ...
 *     mrs_adrc_predict(&s, &c, f_applied); // before the next sample, with the LIMITED force
 *
 * update: e = y - xi1; xi += l e; U = kp (r - xi1) - kd xi2 - xi3 (U = b0 T^2 u, m);
 *         F = clamp(g U, +-f_max), g = -1000 / (b0 T^2): computed as f_ep (r - xi1) - f_xi2 xi2 - f_xi3 xi3
 *         with the gains folded (f_ep = kp g, f_xi2 = kd g, f_xi3 = g) and one shared shift, the three
 *         32x32 products summed exactly in 64 bits (30-bit mantissas: no wrap) and rounded once.
 * predict: U = F_applied * force_to_u; w = xi3 + U; xi1 += xi2 + w/2; xi2 += w.
 * Bumpless start: the first update after reset sets xi = (y, 0, 0).
 *
 * Scaling and overflow: the states are int32, each in its own format (DOMAIN.md section 5's
 * 32-bit states): xi1 in Q0.31 m like y; xi2 = T y' in Q(-s2).(31+s2) m and xi3 = T^2 f in
 * Q(-s3).(31+s3) m, s2 = xi2_sh and s3 = xi3_sh chosen by mrseat.fw.coefficients from T and bounds on
 * the seat velocity and the total disturbance (at 2 kHz: s2 = 8, +-3.9 mm, LSB 9e-13 m; s3 = 11
 * or 12). The fine formats matter: with Table 3's observer (w0 T = 0.00425) l3 = 7.6e-8, and in
 * Q0.31 a correction l3 e is below one LSB unless |e| > 3 mm (measured: 35 N output error
 * against the float law); in it is below one LSB only for |e| < 0.2 um, and the output is
 * within 0.003 N of the float law for both presets. The gains l2, l3, the U -> xi3 gain and the
 * law's f_xi2, f_xi3 carry the formats (l2 = 1.5 (1-beta)^2 (1+beta) 2^s2, ...). Corrections
 * are rounded products (mrs_mul_coef); sums saturate (QADD on a Cortex-M4); the prediction
 * rounds w / 2 and xi2 + w / 2 into the coarser formats (ties toward +infinity). Forces are
 * Q15.16 N. Nothing wraps.
 */
#ifndef MRS_ADRC_H
#define MRS_ADRC_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/** ADRC coefficients (const-able; designed by mrseat.fw.coefficients). */
typedef struct {
    mrs_coef_t l1;         /**< observer gain 1 - beta^3: Q0.31 m of e -> Q0.31 m of xi1 */
    mrs_coef_t l2;         /**< observer gain 1.5 (1-beta)^2 (1+beta): Q0.31 m of e -> xi2's format */
    mrs_coef_t l3;         /**< observer gain (1-beta)^3: Q0.31 m of e -> xi3's format */
    mrs_coef_t f_ep;       /**< kp g: Q0.31 m of r - xi1 -> Q15.16 N (kp = (wc T)^2, g = -1000 / (b0 T^2) scaled) */
    mrs_coef_t f_xi2;      /**< kd g: xi2 (its format) -> Q15.16 N (kd = 2 zeta wc T) */
    mrs_coef_t f_xi3;      /**< g: xi3 (its format) -> Q15.16 N; f_ep, f_xi2, f_xi3 share one shift, |m| < 2^30 */
    mrs_coef_t force_to_u; /**< Q15.16 N -> U in xi3's format: -b0 T^2 / 1000 scaled */
    uint32_t xi2_sh;       /**< xi2 is Q(-xi2_sh).(31+xi2_sh) m, 0 <= xi2_sh <= xi3_sh */
    uint32_t xi3_sh;       /**< xi3 and U are Q(-xi3_sh).(31+xi3_sh) m, xi3_sh <= 30 */
    int32_t f_max;         /**< force demand limit, Q15.16 N, > 0 */
} mrs_adrc_coeffs_t;

/** ADRC state (caller-owned). */
typedef struct {
    int32_t xi1;  /**< y estimate, Q0.31 m */
    int32_t xi2;  /**< T y' estimate, Q(-xi2_sh).(31+xi2_sh) m */
    int32_t xi3;  /**< T^2 f estimate, Q(-xi3_sh).(31+xi3_sh) m */
    bool started; /**< false until the first update (bumpless start) */
} mrs_adrc_t;

/**
 * The coefficients are usable: f_ep, f_xi2 and f_xi3 share their shift and have |m| < 2^30,
 * xi2_sh <= xi3_sh <= 30, f_max > 0.
 */
bool mrs_adrc_coeffs_ok(const mrs_adrc_coeffs_t *c);

/** Clear the state; the next update starts bumplessly. */
void mrs_adrc_reset(mrs_adrc_t *s);

/**
 * After a sample: observer correction and control law.
 * @param y measured output, Q0.31 m
 * @param r reference, Q0.31 m
 * @return damper force demand, Q15.16 N, within +-f_max
 */
int32_t mrs_adrc_update(mrs_adrc_t *s, const mrs_adrc_coeffs_t *c, int32_t y, int32_t r);

/**
 * Before the next sample: observer prediction with the force actually applied.
 * @param f_applied the limited damper force, Q15.16 N
 */
void mrs_adrc_predict(mrs_adrc_t *s, const mrs_adrc_coeffs_t *c, int32_t f_applied);

#ifdef __cplusplus
}
#endif

#endif /* MRS_ADRC_H */

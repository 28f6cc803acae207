/**
 * @file driver.h
 * @brief The current driver's model in the controller, and the inverse of its lag.
 *
 * The MR coil and its driver are a first-order lag of time constant tau between the commanded and
 * the fluid current. The controller keeps a model of the fluid current, i_model, and puts the law's
 * current through the lag's exact inverse over one period:
 *
 *     i_cmd   = clamp(g i_des - g e i_model, 0, I_max),   e = exp(-T / tau), g = 1 / (1 - e)
 *     i_model = e i_model + (1 - e) i_out                  (i_out: what the supervisor let out)
 *
 * Clamped, this drives the coil as fast as the driver allows toward the law's current. With `on`
 * false (tau = 0: no lag to invert) i_cmd = i_des and i_model = i_out.
 *
 * Scaling and overflow: currents Q15.16 A; g and -g e share one shift, e and 1 - e another
 * (mrs_mul2_coef: each pair's exact sum rounded once and saturated, then clamped).
 */
#ifndef MRS_DRIVER_H
#define MRS_DRIVER_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/** Driver-model coefficients (mrseat.fw.coefficients.driver_coeffs). */
typedef struct {
    mrs_coef_t e;     /**< exp(-T / tau) [-]; shares its shift with one_e */
    mrs_coef_t one_e; /**< 1 - e [-] */
    mrs_coef_t g;     /**< 1 / (1 - e) [-]; shares its shift with neg_ge */
    mrs_coef_t neg_ge; /**< -e / (1 - e) [-] */
    bool on;          /**< invert the lag (tau > 0) */
} mrs_driver_coeffs_t;

/** The coefficients are usable: each pair shares its shift, mantissas not -2^31. */
bool mrs_driver_coeffs_ok(const mrs_driver_coeffs_t *c);

/** The current to command (Q15.16 A, in [0, i_max]) for the law's current i_des and the model i_model. */
int32_t mrs_driver_command(const mrs_driver_coeffs_t *c, int32_t i_model, int32_t i_des, int32_t i_max);

/** The model's fluid current after a period with i_out commanded (Q15.16 A). */
int32_t mrs_driver_model(const mrs_driver_coeffs_t *c, int32_t i_model, int32_t i_out);

#ifdef __cplusplus
}
#endif

#endif /* MRS_DRIVER_H */

/**
 * @file pid.h
 * @brief PID baseline (paper Table 3) on y = zs, in force units, fixed point.
 *
 * Equivalent to the float law u = kp e + I - kd d [kN], e = r - y with r = 0,
 * F = -1000 u [N], d the measured dy/dt through a first-order filter, and
 * back-calculation anti-windup against the force the limiter let through:
 *
 *     update:  dq += (1 - ad) ((y - y_prev) - dq)        (dq = T * filtered y')
 *              F  = clamp(c_p y + F_i + c_d dq, +-f_max)
 *     commit:  F_i += c_i y + c_aw (F_applied - F)
 *
 * with c_p = 1000 kp, c_d = 1000 kd / T, c_i = 1000 ki T, c_aw = T / Tt
 * (scaled to the formats below by mrseat.fw.coefficients).
 *
 * Scaling and overflow: y and dq Q0.31 m; F, F_i Q15.16 N; 32x32->64 rounded
 * products, saturating sums. The first update sets y_prev = y (no kick).
 */
#ifndef MRS_PID_H
#define MRS_PID_H

#include <stdbool.h>
#include <stdint.h>

#include "mrs/fixed.h"

#ifdef __cplusplus
extern "C" {
#endif

/** PID coefficients. */
typedef struct {
    mrs_coef_t c_p;     /**< Q0.31 m -> Q15.16 N: 1000 kp */
    mrs_coef_t c_i;     /**< Q0.31 m -> Q15.16 N per sample: 1000 ki T */
    mrs_coef_t c_d;     /**< Q0.31 m -> Q15.16 N: 1000 kd / T */
    mrs_coef_t c_filt;  /**< 1 - ad, derivative filter [-] */
    mrs_coef_t c_aw;    /**< T / Tt, anti-windup [-] */
    int32_t f_max;      /**< force demand limit, Q15.16 N */
} mrs_pid_coeffs_t;

/** PID state. */
typedef struct {
    int32_t f_i;    /**< integral term, Q15.16 N */
    int32_t dq;     /**< filtered per-sample change of y, Q0.31 m */
    int32_t y_prev; /**< previous y, Q0.31 m */
    int32_t f_cmd;  /**< last (clamped) demand, Q15.16 N */
    int32_t y;      /**< last y, Q0.31 m */
    bool started;
} mrs_pid_t;

void mrs_pid_reset(mrs_pid_t *s);

/** After a sample: force demand, Q15.16 N, from y in Q0.31 m. */
int32_t mrs_pid_update(mrs_pid_t *s, const mrs_pid_coeffs_t *c, int32_t y);

/** Before the next sample: integrate with the force actually applied (Q15.16 N). */
void mrs_pid_commit(mrs_pid_t *s, const mrs_pid_coeffs_t *c, int32_t f_applied);

#ifdef __cplusplus
}
#endif

#endif /* MRS_PID_H */

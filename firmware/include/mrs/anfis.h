/**
 * @file anfis.h
 * @brief Evaluation of a compiled ANFIS inverse (desired force -> coil current).
 *
 * A first-order Sugeno ANFIS with Gaussian membership functions, compiled by
 * `mrseat anfis compile` into const tables (firmware/generated/mrs_anfis_model.c):
 *
 *   1. each input u_j (in its Q format) is clipped to the training range;
 *   2. each membership function k of input j: t = (u_j - c_k) / sigma_k as
 *      Q7.24 (a coefficient multiply), mu_k = exp(-t^2 / 2) by the exp table (Q2.30);
 *   3. rule strength w_r = prod_j mu_(rule r, input j) (Q2.30 products, rounded);
 *   4. rule output f_r = b_r + sum_j a_rj u_j (Q15.16 A; a_rj coefficients);
 *   5. I = sum_r w_r f_r / sum_r w_r (64-bit sums of w_r >> 8, one integer
 *      division), clipped to [0, i_max]. If every rule underflows (inputs far
 *      outside the training range, impossible after step 1 for the grid start)
 *      the result is 0 A.
 *
 * Inputs (MRS_ANFIS_INPUTS = 5): x (Q7.24 m), v (Q11.20 m/s), third (v(k-1) in
 * Q11.20 m/s, or the hysteresis zeta in Q2.30 when the model was trained on
 * the hysteresis state), f (Q15.16 N), f(k-1) (Q15.16 N).
 */
#ifndef MRS_ANFIS_H
#define MRS_ANFIS_H

#include <stdint.h>

#include "mrs/fixed.h"

/** The mrs_anfis_model_t layout below: generated models (mrs_anfis_model.h, MRS_ANFIS_MODEL_FORMAT) must match it. */
#define MRS_ANFIS_MODEL_LAYOUT 1

#ifdef __cplusplus
extern "C" {
#endif

#define MRS_ANFIS_INPUTS 5

/** A compiled model (const; generated). */
typedef struct {
    uint8_t n_rules;                  /**< rules R */
    uint8_t n_mfs;                    /**< membership functions U (all inputs) */
    uint8_t third_is_zeta;            /**< 1: third input is zeta, 0: v(k-1) */
    int32_t lo[MRS_ANFIS_INPUTS];     /**< input clip range, input formats */
    int32_t hi[MRS_ANFIS_INPUTS];
    int32_t i_max;                    /**< output clip, Q15.16 A */
    const uint8_t *mf_input;          /**< [U] input of each MF */
    const int32_t *mf_center;         /**< [U] centre, input format */
    const mrs_coef_t *mf_inv_sigma;   /**< [U] 1/sigma: input format -> Q7.24 */
    const uint8_t *rule_mf;           /**< [R * 5] MF of each rule and input */
    const int32_t *rule_bias;         /**< [R] b_r, Q15.16 A */
    const mrs_coef_t *rule_coef;      /**< [R * 5] a_rj: input format -> Q15.16 A */
} mrs_anfis_model_t;

/** The current (Q15.16 A) for the 5 inputs of the model's input list. */
int32_t mrs_anfis_eval(const mrs_anfis_model_t *m, const int32_t in[MRS_ANFIS_INPUTS]);

#ifdef __cplusplus
}
#endif

#endif /* MRS_ANFIS_H */

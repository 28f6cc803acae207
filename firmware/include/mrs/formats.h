/**
 * @file formats.h
 * @brief Fixed-point formats of the physical signals at the controller's boundary.
 *
 * Every signal is an int32_t in SI units with a stated number of fraction
 * bits (Qm.n: m integer bits, n fraction bits, plus sign):
 *
 * | signal                    | unit  | format  | resolution    | range        |
 * |---------------------------|-------|---------|---------------|--------------|
 * | displacement              | m     | Q7.24   | 5.96e-8 m     | +-128 m      |
 * | velocity                  | m/s   | Q11.20  | 9.54e-7 m/s   | +-2048 m/s   |
 * | acceleration              | m/s^2 | Q15.16  | 1.53e-5 m/s^2 | +-32768      |
 * | force                     | N     | Q15.16  | 1.53e-5 N     | +-32768 N    |
 * | current                   | A     | Q15.16  | 1.53e-5 A     | +-32768 A    |
 * | ADRC / estimator position | m     | Q0.31   | 4.66e-10 m    | +-1 m        |
 * | estimator base velocity   | m/s   | Q4.27   | 7.45e-9 m/s   | +-16 m/s     |
 *
 * The ADRC observer's time-scaled states xi1 = y, xi2 = T y', xi3 = T^2 f are
 * all lengths and share the Q0.31 metre format (DOMAIN.md section 5).
 */
#ifndef MRS_FORMATS_H
#define MRS_FORMATS_H

#define MRS_POS_FRAC_BITS 24   /**< displacement, Q7.24 m */
#define MRS_VEL_FRAC_BITS 20   /**< velocity, Q11.20 m/s */
#define MRS_ACC_FRAC_BITS 16   /**< acceleration, Q15.16 m/s^2 */
#define MRS_FORCE_FRAC_BITS 16 /**< force, Q15.16 N */
#define MRS_CUR_FRAC_BITS 16   /**< current, Q15.16 A */
#define MRS_STATE_FRAC_BITS 31 /**< ADRC and estimator positions, Q0.31 m */
#define MRS_V0_FRAC_BITS 27    /**< estimator base velocity, Q4.27 m/s */

#endif /* MRS_FORMATS_H */

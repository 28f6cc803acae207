/**
 * @file compiler.h
 * @brief The compiler attributes the firmware uses, each with a plain C99 fallback.
 *
 * MRS_MUST_CHECK marks a status that must not be ignored; MRS_ALWAYS_INLINE asks for a function to be
 * inlined into its callers in the same translation unit (the target build is one, CMake's unity build):
 * the E2E receiver's per-frame calls, whose call overhead is a fifth of their cost on the M4, the frame
 * codec's pack and unpack (the fields nobody reads go), the comfort law and the damper's motion terms in
 * the controller's sample. Each was measured (docs/target.md); inlining more (the range, the estimator,
 * the frame reception into mrs_ecu_rx) cost instructions, by register pressure, and was left out.
 * MRS_LIKELY / MRS_UNLIKELY tell the compiler which way a test usually goes, so that it lays the usual
 * path out straight and the rare one aside (an executed branch back saved per test): the fixed-point
 * products' usual shift and no saturation, a well-formed SENSOR frame with the expected counter and a
 * VALID state machine. They change no value; on the M4 they took about 30 instructions off the step.
 */
#ifndef MRS_COMPILER_H
#define MRS_COMPILER_H

#if defined(__GNUC__) || defined(__clang__)
#define MRS_MUST_CHECK __attribute__((warn_unused_result))
#define MRS_ALWAYS_INLINE __attribute__((always_inline)) inline
#define MRS_LIKELY(c) (__builtin_expect(!!(c), 1) != 0)
#define MRS_UNLIKELY(c) (__builtin_expect(!!(c), 0) != 0)
#else
#define MRS_MUST_CHECK
#define MRS_ALWAYS_INLINE inline
#define MRS_LIKELY(c) (c)
#define MRS_UNLIKELY(c) (c)
#endif

#endif /* MRS_COMPILER_H */

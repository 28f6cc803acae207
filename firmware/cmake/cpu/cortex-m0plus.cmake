# Cortex-M0+ (ARMv6-M: no divide instruction, no DSP extension).
set(MRS_CPU_FLAGS "-mcpu=cortex-m0plus -mthumb -mfloat-abi=soft")

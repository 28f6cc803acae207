# Cortex-M4 (ARMv7E-M: hardware divide, DSP extension). The core uses no
# floating point, so the soft-float ABI is chosen: no FPU context to save.
set(MRS_CPU_FLAGS "-mcpu=cortex-m4 -mthumb -mfloat-abi=soft")

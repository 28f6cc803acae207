# Toolchain: GNU Arm Embedded (arm-none-eabi-gcc), bare metal.
#   cmake -S . -B build-m4  -DCMAKE_TOOLCHAIN_FILE=firmware/cmake/arm-none-eabi.cmake -DMRS_CPU=cortex-m4
#   cmake -S . -B build-m0p -DCMAKE_TOOLCHAIN_FILE=firmware/cmake/arm-none-eabi.cmake -DMRS_CPU=cortex-m0plus
# Compiler part here; the CPU part in cpu/<MRS_CPU>.cmake (STYLE.md section 13).
set(CMAKE_SYSTEM_NAME Generic)
set(CMAKE_SYSTEM_PROCESSOR arm)
set(CMAKE_C_COMPILER arm-none-eabi-gcc)
set(CMAKE_ASM_COMPILER arm-none-eabi-gcc)
set(CMAKE_OBJCOPY arm-none-eabi-objcopy CACHE FILEPATH "")
set(CMAKE_SIZE arm-none-eabi-size CACHE FILEPATH "")
set(CMAKE_NM arm-none-eabi-nm CACHE FILEPATH "")
# static libraries only: no host executables are linked while testing the compiler
set(CMAKE_TRY_COMPILE_TARGET_TYPE STATIC_LIBRARY)

if(NOT DEFINED MRS_CPU)
  set(MRS_CPU cortex-m4 CACHE STRING "Target CPU: cortex-m4 or cortex-m0plus")
endif()
include(${CMAKE_CURRENT_LIST_DIR}/cpu/${MRS_CPU}.cmake)

set(CMAKE_C_FLAGS_INIT "${MRS_CPU_FLAGS} -ffunction-sections -fdata-sections")
set(CMAKE_EXE_LINKER_FLAGS_INIT "${MRS_CPU_FLAGS} -Wl,--gc-sections -Wl,--print-memory-usage")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)

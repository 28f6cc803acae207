# The QEMU board port (cross builds only, -DMRS_BOARD=qemu):
#   cortex-m4     -> qemu-system-arm -M mps2-an386 (Arm MPS2 AN386, Cortex-M4), mps2-an386.ld
#   cortex-m0plus -> qemu-system-arm -M microbit   (nRF51, Cortex-M0 = ARMv6-M like the M0+), microbit.ld
# Builds mrs_board_qemu (startup, vector table, semihosting), the flashable image mrseat_mps2.elf
# (SysTick at the control rate -> mrs_ecu_period) and, with MRS_BUILD_TESTS, the C test programs of
# firmware/tests/ for the target; ctest runs them in QEMU through tools/qemu_run.py.
if(MRS_CPU STREQUAL "cortex-m4")
  set(MRS_QEMU_MACHINE mps2-an386 CACHE INTERNAL "")
  set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/mps2-an386.ld)
  set(_hz 25000000u)
elseif(MRS_CPU STREQUAL "cortex-m0plus")
  set(MRS_QEMU_MACHINE microbit CACHE INTERNAL "")
  set(_ld ${CMAKE_CURRENT_SOURCE_DIR}/microbit.ld)
  set(_hz 16000000u)
else()
  message(FATAL_ERROR "MRS_BOARD=qemu: no QEMU machine for MRS_CPU=${MRS_CPU} (cortex-m4 or cortex-m0plus)")
endif()

find_package(Python3 COMPONENTS Interpreter REQUIRED)
set(MRS_QEMU_EMULATOR ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/qemu_run.py --machine ${MRS_QEMU_MACHINE} --
    CACHE INTERNAL "how ctest runs a target ELF")

add_library(mrs_board_qemu STATIC startup.c semihost.c)
target_include_directories(mrs_board_qemu PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_compile_options(mrs_board_qemu PRIVATE ${MRS_FIRMWARE_C_FLAGS})
set(MRS_BOARD_LD ${_ld} CACHE INTERNAL "")
set(MRS_BOARD_SECTIONS_LD ${CMAKE_CURRENT_SOURCE_DIR}/sections.ld CACHE INTERNAL "")
set(MRS_BOARD_LINK_OPTIONS -nostartfiles -T${_ld} -L${CMAKE_CURRENT_SOURCE_DIR} CACHE INTERNAL "")

# mrs_board_link(target [TESTS]): the startup, the linker script and a map file next to the ELF.
# Test programs get newlib's semihosted stdio (rdimon, full printf/scanf); the image gets nano and no I/O.
function(mrs_board_link target)
  target_link_libraries(${target} PRIVATE mrs_board_qemu mrs::firmware)
  target_link_options(${target} PRIVATE ${MRS_BOARD_LINK_OPTIONS} -Wl,-Map=$<TARGET_FILE:${target}>.map)
  if(ARGN STREQUAL "TESTS")
    target_link_options(${target} PRIVATE --specs=rdimon.specs)
  else()
    target_link_options(${target} PRIVATE --specs=nano.specs --specs=nosys.specs)
  endif()
  set_target_properties(${target} PROPERTIES SUFFIX ".elf" LINK_DEPENDS "${MRS_BOARD_LD};${MRS_BOARD_SECTIONS_LD}")
endfunction()

add_executable(mrseat_mps2 main.c hal_mps2.c ${CMAKE_CURRENT_SOURCE_DIR}/../common/mrs_hal_can_inputs.c)
target_include_directories(mrseat_mps2 PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../common)
target_compile_options(mrseat_mps2 PRIVATE ${MRS_FIRMWARE_C_FLAGS})
target_compile_definitions(mrseat_mps2 PRIVATE MRS_BOARD_CPU_HZ=${_hz})
mrs_board_link(mrseat_mps2)
set_target_properties(mrseat_mps2 PROPERTIES CROSSCOMPILING_EMULATOR "${MRS_QEMU_EMULATOR}")
if(MRS_BUILD_TESTS)
  add_test(NAME board_image_systick COMMAND mrseat_mps2)
endif()

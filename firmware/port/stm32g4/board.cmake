# The STM32G474 board port (cross builds: -DMRS_BOARD=stm32g4, or cmake --preset stm32g474).
# Builds mrseat_stm32g474.elf with its map file, .hex and .bin next to it, and the stack usage files
# (-fstack-usage, -fcallgraph-info=su) that tools/stm32_bounds.py reads. The image is linked with link-time
# optimisation: the port's HAL functions and the core's entry points are inlined into the timer's interrupt
# across the port boundary (the core is one translation unit already), which takes the worst period from
# 12.05 to under 10 us (docs/target.md). The startup file stays outside it: the reset handler runs from flash
# before the code is copied into CCM SRAM (stm32g474.ld). The compiler's stack figures then come from the
# link's code generation: lto-ltrans*.su next to the image (-dumpdir).
if(NOT MRS_CPU STREQUAL "cortex-m4")
  message(FATAL_ERROR "MRS_BOARD=stm32g4 is a Cortex-M4: -DMRS_CPU=cortex-m4")
endif()
set(_dir ${CMAKE_CURRENT_LIST_DIR})
set(_ld ${_dir}/stm32g474.ld)
# (a compiler without it stops the configuration with CMake's own error, policy CMP0069; check_ipo_supported()
# cannot tell here: its test links a hosted program)
set_property(TARGET mrs_firmware PROPERTY INTERPROCEDURAL_OPTIMIZATION ON)
target_compile_options(mrs_firmware PRIVATE -fstack-usage -fcallgraph-info=su)
add_executable(mrseat_stm32g474 ${_dir}/main.c ${_dir}/hal_stm32g4.c ${_dir}/startup.c
               ${_dir}/../common/mrs_hal_can_inputs.c)
target_include_directories(mrseat_stm32g474 PRIVATE ${_dir} ${_dir}/../common)
target_compile_options(mrseat_stm32g474 PRIVATE ${MRS_FIRMWARE_C_FLAGS} -fstack-usage -fcallgraph-info=su)
target_link_libraries(mrseat_stm32g474 PRIVATE mrs::firmware)
target_link_options(mrseat_stm32g474 PRIVATE -nostartfiles -T${_ld} --specs=nano.specs --specs=nosys.specs
                    -Wl,-Map=$<TARGET_FILE:mrseat_stm32g474>.map
                    -fstack-usage -fcallgraph-info=su -dumpdir $<TARGET_FILE_DIR:mrseat_stm32g474>/lto-)
# the reset handler copies the code memcpy lives in: no loop may become a call to it; and it stays in flash
set_source_files_properties(${_dir}/startup.c PROPERTIES COMPILE_OPTIONS "-fno-tree-loop-distribute-patterns;-fno-lto")
set_target_properties(mrseat_stm32g474 PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${_ld} INTERPROCEDURAL_OPTIMIZATION ON)
add_custom_command(TARGET mrseat_stm32g474 POST_BUILD
  COMMAND ${CMAKE_OBJCOPY} -O ihex $<TARGET_FILE:mrseat_stm32g474> $<TARGET_FILE_DIR:mrseat_stm32g474>/mrseat_stm32g474.hex
  COMMAND ${CMAKE_OBJCOPY} -O binary $<TARGET_FILE:mrseat_stm32g474> $<TARGET_FILE_DIR:mrseat_stm32g474>/mrseat_stm32g474.bin
  COMMENT "mrseat_stm32g474: .hex and .bin")

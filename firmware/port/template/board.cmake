# Template board (-DMRS_BOARD=template): the skeleton of a port (docs/porting.md). Copy the folder, fill in
# hal_template.c, board.h, startup.c's vectors and template.ld for the part.
set(_dir ${CMAKE_CURRENT_LIST_DIR})
set(_ld ${_dir}/template.ld)
add_executable(mrseat_template ${_dir}/main.c ${_dir}/startup.c)
target_include_directories(mrseat_template PRIVATE ${_dir} ${_dir}/../common)
target_compile_options(mrseat_template PRIVATE ${MRS_FIRMWARE_C_FLAGS})
# startup.c copies with loops: no library call may stand in for them before .data is there
set_source_files_properties(${_dir}/startup.c PROPERTIES COMPILE_OPTIONS -fno-tree-loop-distribute-patterns)
target_link_libraries(mrseat_template PRIVATE mrs_port_template mrs::firmware)
target_link_options(mrseat_template PRIVATE -nostartfiles -T${_ld} --specs=nano.specs --specs=nosys.specs
                    -Wl,-Map=$<TARGET_FILE:mrseat_template>.map)
set_target_properties(mrseat_template PROPERTIES SUFFIX ".elf" LINK_DEPENDS ${_ld})

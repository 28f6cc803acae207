# C test programs. They read the same vector files as the Python tests.
# In a cross build with the QEMU board port (-DMRS_BOARD=qemu -DMRS_BUILD_TESTS=ON) the same programs are
# linked for the target and ctest runs them in qemu-system-arm (tools/qemu_run.py), reading the vector files
# over semihosting: every output is checked bit for bit there as on the host.
set(MRS_VECTOR_DIR ${PROJECT_SOURCE_DIR}/tests/vectors)

if(CMAKE_CROSSCOMPILING)
  if(NOT MRS_BOARD STREQUAL "qemu")
    message(FATAL_ERROR "MRS_BUILD_TESTS in a cross build needs a board to run on: -DMRS_BOARD=qemu")
  endif()
endif()

function(mrs_add_c_test name)
  add_executable(${name} ${name}.c)
  target_compile_options(${name} PRIVATE ${MRS_FIRMWARE_C_FLAGS})
  if(CMAKE_CROSSCOMPILING)
    mrs_board_link(${name} TESTS)
    set_target_properties(${name} PROPERTIES CROSSCOMPILING_EMULATOR "${MRS_QEMU_EMULATOR}")
  else()
    target_link_libraries(${name} PRIVATE mrs::firmware)
  endif()
  if(MRS_SANITIZE)
    target_compile_options(${name} PRIVATE ${MRS_SANITIZE_FLAGS})
    target_link_options(${name} PRIVATE ${MRS_SANITIZE_FLAGS})
  endif()
endfunction()

mrs_add_c_test(test_vectors)
add_test(NAME fixed_ops_vectors COMMAND test_vectors ${MRS_VECTOR_DIR}/fixed_ops.csv)

mrs_add_c_test(test_controllers)
add_test(NAME adrc_table3_vectors COMMAND test_controllers adrc ${MRS_VECTOR_DIR}/adrc_table3.csv)
add_test(NAME adrc_tuned_vectors COMMAND test_controllers adrc ${MRS_VECTOR_DIR}/adrc_tuned.csv)
add_test(NAME pid_table3_vectors COMMAND test_controllers pid ${MRS_VECTOR_DIR}/pid_table3.csv)
add_test(NAME absmotion_vectors COMMAND test_controllers absmotion ${MRS_VECTOR_DIR}/absmotion.csv)
add_test(NAME controller_adrc_vectors COMMAND test_controllers controller ${MRS_VECTOR_DIR}/controller_adrc.csv)
add_test(NAME controller_pid_vectors COMMAND test_controllers controller ${MRS_VECTOR_DIR}/controller_pid.csv)
add_test(NAME anfis_default_vectors COMMAND test_controllers anfis ${MRS_VECTOR_DIR}/anfis_default.csv)
add_test(NAME ecu_frames_vectors COMMAND test_controllers ecu ${MRS_VECTOR_DIR}/ecu_frames.csv)

if(CMAKE_CROSSCOMPILING)
  mrs_add_c_test(test_e2e)
  add_test(NAME e2e_profile1 COMMAND test_e2e)
  return() # test_app exercises the host port (port/host); the board image is tested by board_image_systick
endif()

add_executable(test_app test_app.c)
target_link_libraries(test_app PRIVATE mrs::port_host mrs::firmware)
target_compile_options(test_app PRIVATE ${MRS_FIRMWARE_C_FLAGS})
if(MRS_SANITIZE)
  target_compile_options(test_app PRIVATE ${MRS_SANITIZE_FLAGS})
  target_link_options(test_app PRIVATE ${MRS_SANITIZE_FLAGS})
endif()
add_test(NAME app_host_port COMMAND test_app)

mrs_add_c_test(test_e2e)
add_test(NAME e2e_profile1 COMMAND test_e2e)

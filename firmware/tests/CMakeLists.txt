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
  cmake_parse_arguments(T "" "SOURCE" "" ${ARGN})
  if(NOT T_SOURCE)
    set(T_SOURCE ${name}.c)
  endif()
  add_executable(${name} ${T_SOURCE})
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
# the same rows with the portable C form of every saturating sum (fixed.h: no QADD, no overflow builtins)
mrs_add_c_test(test_vectors_portable SOURCE test_vectors.c)
target_compile_definitions(test_vectors_portable PRIVATE MRS_FIXED_PORTABLE)
add_test(NAME fixed_ops_vectors_portable COMMAND test_vectors_portable ${MRS_VECTOR_DIR}/fixed_ops.csv)

mrs_add_c_test(test_controllers)
# one test per vector file, named after it: MODE:FILE (tests/vectors/FILE.csv, which the Python tests read too)
foreach(_t adrc:adrc_table3 adrc:adrc_tuned pid:pid_table3 absmotion:absmotion controller:controller_adrc
           controller:controller_pid controller:controller_comfort controller:controller_sky anfis:anfis_default
           lookup:lookup_default ecu:ecu_frames ecu:ecu_frames_lookup)
  string(REPLACE ":" ";" _t ${_t})
  list(GET _t 0 _mode)
  list(GET _t 1 _file)
  add_test(NAME ${_file}_vectors COMMAND test_controllers ${_mode} ${MRS_VECTOR_DIR}/${_file}.csv)
endforeach()

if(CMAKE_CROSSCOMPILING)
  mrs_add_c_test(test_e2e)
  add_test(NAME e2e_profile1 COMMAND test_e2e)
  return() # test_app exercises the host port (port/host); the board image is tested by board_image_systick
endif()

# the same ECU rows through mrs_ecu_service (service.h) and the host port's HAL: the port kit's period
mrs_add_c_test(test_service SOURCE test_controllers.c)
target_compile_definitions(test_service PRIVATE MRS_TEST_SERVICE)
target_link_libraries(test_service PRIVATE mrs::port_host)
add_test(NAME ecu_service_vectors COMMAND test_service ecu-service ${MRS_VECTOR_DIR}/ecu_frames.csv)
add_test(NAME ecu_service_lookup_vectors COMMAND test_service ecu-service ${MRS_VECTOR_DIR}/ecu_frames_lookup.csv)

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

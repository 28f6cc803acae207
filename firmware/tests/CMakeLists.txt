# C test programs. They read the same vector files as the Python tests.
set(MRS_VECTOR_DIR ${PROJECT_SOURCE_DIR}/tests/vectors)

function(mrs_add_c_test name)
  add_executable(${name} ${name}.c)
  target_link_libraries(${name} PRIVATE mrs::firmware)
  target_compile_options(${name} PRIVATE ${MRS_FIRMWARE_C_FLAGS})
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

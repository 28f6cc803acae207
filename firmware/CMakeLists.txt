# The firmware core: C99, no heap, no floating point, only the freestanding
# headers stdint.h, stdbool.h, stddef.h and string.h.
file(GLOB MRS_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c)

add_library(mrs_firmware STATIC ${MRS_FIRMWARE_SOURCES})
add_library(mrs::firmware ALIAS mrs_firmware)
target_include_directories(mrs_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_options(mrs_firmware PRIVATE ${MRS_FIRMWARE_C_FLAGS})
set_target_properties(mrs_firmware PROPERTIES POSITION_INDEPENDENT_CODE ON)
if(MRS_SANITIZE)
  target_compile_options(mrs_firmware PRIVATE ${MRS_SANITIZE_FLAGS})
endif()

if(MRS_BUILD_TESTS)
  add_subdirectory(tests)
endif()

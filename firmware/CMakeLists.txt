# The firmware core: C99, no heap, no floating point, only the freestanding
# headers stdint.h, stdbool.h, stddef.h and string.h.
# generated/ holds the committed output of the code generators in tools/ (banner, staleness-checked).
file(GLOB MRS_FIRMWARE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.c
     ${CMAKE_CURRENT_SOURCE_DIR}/generated/*.c)

add_library(mrs_firmware STATIC ${MRS_FIRMWARE_SOURCES})
add_library(mrs::firmware ALIAS mrs_firmware)
target_include_directories(mrs_firmware PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                           ${CMAKE_CURRENT_SOURCE_DIR}/generated)
target_compile_options(mrs_firmware PRIVATE ${MRS_FIRMWARE_C_FLAGS})
# On target the core is compiled as one translation unit (CMake's unity build), so that the compiler
# inlines across modules as it does within one: about 100 instructions less a control step on the M4
# (tools/target_cost.py). Same code, same results (the vectors are checked on target); the modules'
# static names are distinct, and a clash would not compile. tools/target_cost.py attributes the unity
# object's sections (-ffunction-sections) back to their modules. MRS_UNITY_BUILD=OFF compiles per file.
option(MRS_UNITY_BUILD "Cross builds: compile the firmware core as one translation unit" ON)
if(CMAKE_CROSSCOMPILING AND MRS_UNITY_BUILD)
  set_target_properties(mrs_firmware PROPERTIES UNITY_BUILD ON UNITY_BUILD_MODE BATCH UNITY_BUILD_BATCH_SIZE 0)
  # app.c and service.c call the port's HAL: their own objects, linked only where a port uses them
  set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/app.c ${CMAKE_CURRENT_SOURCE_DIR}/src/service.c
                              PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
if(NOT CMAKE_CROSSCOMPILING)
  # the cffi extension links it into a shared object; the target build stays position-dependent
  set_target_properties(mrs_firmware PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()
if(MRS_SANITIZE)
  target_compile_options(mrs_firmware PRIVATE ${MRS_SANITIZE_FLAGS})
endif()

# Template port: compiled with the firmware flags (also for the ARM targets) so it keeps building.
add_library(mrs_port_template STATIC ${CMAKE_CURRENT_SOURCE_DIR}/port/template/hal_template.c)
target_link_libraries(mrs_port_template PUBLIC mrs::firmware)
target_compile_options(mrs_port_template PRIVATE ${MRS_FIRMWARE_C_FLAGS})

# Host port: in-memory HAL and batch calls for the Python binding and the C tests (not flashed).
if(NOT CMAKE_CROSSCOMPILING)
  add_library(mrs_port_host STATIC ${CMAKE_CURRENT_SOURCE_DIR}/port/host/batch.c
              ${CMAKE_CURRENT_SOURCE_DIR}/port/host/hal_host.c ${CMAKE_CURRENT_SOURCE_DIR}/port/host/twin.c)
  add_library(mrs::port_host ALIAS mrs_port_host)
  target_include_directories(mrs_port_host PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/port/host
                             PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/port/common)
  target_link_libraries(mrs_port_host PUBLIC mrs::firmware)
  target_compile_options(mrs_port_host PRIVATE ${MRS_FIRMWARE_C_FLAGS})
  set_target_properties(mrs_port_host PROPERTIES POSITION_INDEPENDENT_CODE ON)
  if(MRS_SANITIZE)
    target_compile_options(mrs_port_host PRIVATE ${MRS_SANITIZE_FLAGS})
  endif()
endif()

# Board ports for cross builds: -DMRS_BOARD=<folder of port/> with a board.cmake (stm32g4), or qemu (the
# emulated boards, port/mps2-an386/CMakeLists.txt). A new board is a folder: docs/porting.md.
set(MRS_BOARD "" CACHE STRING "Board port for a cross build: stm32g4, qemu (mps2-an386 / microbit), or empty for none")
if(NOT MRS_BOARD STREQUAL "" AND NOT CMAKE_CROSSCOMPILING)
  message(FATAL_ERROR "MRS_BOARD=${MRS_BOARD} needs the cross toolchain: -DCMAKE_TOOLCHAIN_FILE=firmware/cmake/arm-none-eabi.cmake")
endif()
if(MRS_BOARD STREQUAL "qemu")
  add_subdirectory(port/mps2-an386)
elseif(NOT MRS_BOARD STREQUAL "" AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/port/${MRS_BOARD}/board.cmake)
  include(${CMAKE_CURRENT_SOURCE_DIR}/port/${MRS_BOARD}/board.cmake)
elseif(NOT MRS_BOARD STREQUAL "")
  message(FATAL_ERROR "unknown MRS_BOARD '${MRS_BOARD}': no firmware/port/${MRS_BOARD}/board.cmake (stm32g4, qemu or empty)")
endif()

if(MRS_BUILD_TESTS)
  add_subdirectory(tests)
endif()

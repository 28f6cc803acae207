# mrseat: MR seat damper controller.
#
# Builds the flashable C99 firmware core (firmware/) as a static library, its
# C test programs (ctest), and, when driven by scikit-build-core during
# `pip install`, the cffi extension module `mrseat._firmware` that the Python
# package loads.
#
#   cmake -S . -B build && cmake --build build && ctest --test-dir build
#   cmake -S . -B build-arm -DCMAKE_TOOLCHAIN_FILE=firmware/cmake/arm-none-eabi.cmake
cmake_minimum_required(VERSION 3.18)
project(mrseat VERSION 0.1.0 LANGUAGES C)

if(DEFINED SKBUILD)
  set(_mrs_python_default ON)
else()
  set(_mrs_python_default OFF)
endif()
if(CMAKE_CROSSCOMPILING)
  set(_mrs_tests_default OFF)
else()
  set(_mrs_tests_default ON)
endif()

option(MRS_BUILD_PYTHON "Build the cffi extension module mrseat._firmware" ${_mrs_python_default})
option(MRS_BUILD_TESTS "Build the C test programs and register them with ctest" ${_mrs_tests_default})
option(MRS_SANITIZE "Build firmware and C tests with -fsanitize=address,undefined" OFF)

# The rules for flashable code, in one place (see docs/firmware.md).
set(MRS_FIRMWARE_C_FLAGS -std=c99 -Wall -Wextra -Wpedantic -Wconversion -Wshadow -Werror)
set(MRS_SANITIZE_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)

if(MRS_BUILD_TESTS)
  enable_testing()
endif()

add_subdirectory(firmware)

if(MRS_BUILD_PYTHON)
  find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
  set(_ffi_c ${CMAKE_CURRENT_BINARY_DIR}/_firmware_ffi.c)
  file(GLOB _mrs_public_headers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/firmware/include/mrs/*.h
       ${CMAKE_CURRENT_SOURCE_DIR}/firmware/port/host/*.h)
  add_custom_command(
    OUTPUT ${_ffi_c}
    COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/src/mrseat/_ffi_build.py ${_ffi_c}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/mrseat/_ffi_build.py ${_mrs_public_headers}
    COMMENT "Generating the cffi wrapper for mrseat._firmware")
  Python_add_library(_firmware MODULE WITH_SOABI ${_ffi_c})
  target_link_libraries(_firmware PRIVATE mrs::port_host mrs::firmware)
  install(TARGETS _firmware LIBRARY DESTINATION mrseat)
endif()

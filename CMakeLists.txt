cmake_minimum_required(VERSION 3.25)
project(inspection_mav VERSION 0.1.0 LANGUAGES C CXX)

# One source tree, two targets: the host (workstation: tests, simulation,
# replay, benchmarks) and the Atom flight image (i686, static). The target is
# chosen by the toolchain file; see toolchain/README.md.
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "" FORCE)
endif()

option(MAV_WERROR "Treat warnings as errors" ON)
set(MAV_SANITIZE "" CACHE STRING "Sanitizer build: '', 'address' (ASan+UBSan) or 'thread' (TSan)")
option(MAV_FUZZ "Build the libFuzzer targets (clang only)" OFF)
option(MAV_BENCHMARKS "Build the benchmarks (host only)" ON)

include(toolchain/project.cmake)
include(toolchain/subdirs.cmake)

enable_testing()
add_subdirectory(hal)
add_subdirectory(drivers)
add_subdirectory(estimation)
add_subdirectory(control)
add_subdirectory(payload)
add_subdirectory(firmware)
add_subdirectory(tests)
mav_write_fuzzer_list()

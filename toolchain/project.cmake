# Shared build settings and the helper functions every folder uses:
#   mav_library(NAME SOURCES... DEPS...)            a static library of ours
#   mav_executable(NAME SOURCES... DEPS...)         a program, into bin/
#   mav_test(NAME SOURCES... DEPS... [LABELS ...])  a Catch2 test program, run by ctest
#   mav_benchmark(NAME SOURCES... DEPS...)          a Google Benchmark program (host only)
#   mav_fuzzer(NAME SOURCES... DEPS...)             a libFuzzer target (MAV_FUZZ=ON only)
include_guard(GLOBAL)

if(CMAKE_CROSSCOMPILING)
  set(MAV_TARGET atom-i686)
else()
  set(MAV_TARGET host-${CMAKE_SYSTEM_PROCESSOR})
endif()
message(STATUS "inspection-mav target: ${MAV_TARGET}")

set(MAV_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor -Wold-style-cast
                 -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
                 -Wformat=2 -Wimplicit-fallthrough)
if(MAV_WERROR)
  list(APPEND MAV_WARNINGS -Werror)
endif()

# ccache, when installed, makes a rebuild in another clone of the tree
# (CI's) nearly free; scripts/build sets CCACHE_BASEDIR so paths are relative.
find_program(MAV_CCACHE ccache)
if(MAV_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${MAV_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${MAV_CCACHE})
endif()

# Compile and link flags for the sanitizer builds.
set(MAV_SAN_FLAGS "")
if(MAV_SANITIZE STREQUAL "address")
  set(MAV_SAN_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
elseif(MAV_SANITIZE STREQUAL "thread")
  set(MAV_SAN_FLAGS -fsanitize=thread -fno-omit-frame-pointer)
elseif(NOT MAV_SANITIZE STREQUAL "")
  message(FATAL_ERROR "MAV_SANITIZE must be '', 'address' or 'thread'")
endif()
if(MAV_FUZZ)
  file(REMOVE ${CMAKE_BINARY_DIR}/fuzzers.tsv.in)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "MAV_FUZZ=ON needs clang (CC=clang CXX=clang++)")
  endif()
  # Everything is instrumented for coverage; only fuzz targets get the libFuzzer main.
  list(APPEND MAV_SAN_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all)
endif()
add_compile_options(${MAV_SAN_FLAGS})
add_link_options(${MAV_SAN_FLAGS})
# The sanitizer and fuzz trees exist to run tests: line tables (-g1) are all a
# sanitizer's stack trace needs (file:line per frame), and cost about 10 % less
# to compile than full -g. -g does not change code generation, so what the
# sanitizers check is the same.
if(MAV_SAN_FLAGS)
  add_compile_options(-g1)
endif()

# gold links in about half the CPU time of the default ld.bfd (docs/benchmarks.md,
# "CI and build time"): 45 test programs per tree, the Atom's linking static
# OpenCV. Used when the toolchain has it (binutils ships it, host and i686);
# g++ only: clang's ASan runtime makes gold print ~130 "Cannot export local
# symbol" warnings per link, and the fuzz tree links just four programs.
option(MAV_LINK_GOLD "Link with ld.gold when the toolchain has it (g++)" ON)
if(MAV_LINK_GOLD AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  include(CheckLinkerFlag)
  check_linker_flag(CXX -fuse-ld=gold MAV_HAVE_LD_GOLD)
  if(MAV_HAVE_LD_GOLD)
    add_link_options(-fuse-ld=gold)
  endif()
endif()

# --- third-party libraries ---------------------------------------------------
find_package(Threads REQUIRED)
if(CMAKE_CROSSCOMPILING)
  # Header-only libraries come from the host's Debian packages; their folders are
  # self-contained, so they are safe on the cross include path.
  if(NOT MAV_THIRDPARTY_PREFIX)
    message(FATAL_ERROR "Atom build needs -DMAV_THIRDPARTY_PREFIX=<toolchain/build-thirdparty output>")
  endif()
  add_library(Eigen3::Eigen INTERFACE IMPORTED)
  target_include_directories(Eigen3::Eigen INTERFACE /usr/include/eigen3)
  set(OpenCV_DIR ${MAV_THIRDPARTY_PREFIX}/lib/cmake/opencv4)
  # toolchain/build-thirdparty builds only these three for i686.
  find_package(OpenCV REQUIRED COMPONENTS core imgproc video
               PATHS ${OpenCV_DIR} NO_DEFAULT_PATH NO_CMAKE_FIND_ROOT_PATH)
  add_library(mav_libusb STATIC IMPORTED)
  set_target_properties(mav_libusb PROPERTIES
    IMPORTED_LOCATION ${MAV_THIRDPARTY_PREFIX}/lib/libusb-1.0.a
    INTERFACE_INCLUDE_DIRECTORIES ${MAV_THIRDPARTY_PREFIX}/include/libusb-1.0)
  add_library(mav_yaml_cpp STATIC IMPORTED)
  set_target_properties(mav_yaml_cpp PROPERTIES
    IMPORTED_LOCATION ${MAV_THIRDPARTY_PREFIX}/lib/libyaml-cpp.a
    INTERFACE_INCLUDE_DIRECTORIES ${MAV_THIRDPARTY_PREFIX}/include)
  # Debian's i386 libsqlite3.a (toolchain/build-thirdparty); it calls dlopen
  # for extensions, which the catalog never loads (ld warns about dlopen in a
  # static program), and needs libm.
  add_library(mav_sqlite3 STATIC IMPORTED)
  set_target_properties(mav_sqlite3 PROPERTIES
    IMPORTED_LOCATION ${MAV_THIRDPARTY_PREFIX}/lib/libsqlite3.a
    INTERFACE_INCLUDE_DIRECTORIES ${MAV_THIRDPARTY_PREFIX}/include
    INTERFACE_LINK_LIBRARIES "m;Threads::Threads")
  # Catch2 v2 is one header; expose only its folder, not the host's /usr/include.
  set(_catch_root ${CMAKE_BINARY_DIR}/third_party_include)
  file(MAKE_DIRECTORY ${_catch_root})
  file(CREATE_LINK /usr/include/catch2 ${_catch_root}/catch2 SYMBOLIC)
  add_library(Catch2::Catch2 INTERFACE IMPORTED)
  target_include_directories(Catch2::Catch2 INTERFACE ${_catch_root})
  # nlohmann/json is header-only too.
  file(CREATE_LINK /usr/include/nlohmann ${_catch_root}/nlohmann SYMBOLIC)
  add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED)
  target_include_directories(nlohmann_json::nlohmann_json INTERFACE ${_catch_root})
  set(MAV_HAVE_BENCHMARK OFF)
  set(MAV_HAVE_IMGCODECS OFF)
else()
  find_package(nlohmann_json 3 REQUIRED)
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
  find_package(OpenCV REQUIRED COMPONENTS core imgproc video calib3d features2d flann imgcodecs)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
  add_library(mav_libusb INTERFACE IMPORTED)
  target_link_libraries(mav_libusb INTERFACE PkgConfig::LIBUSB)
  find_package(yaml-cpp 0.7 REQUIRED)
  add_library(mav_yaml_cpp INTERFACE IMPORTED)
  target_link_libraries(mav_yaml_cpp INTERFACE yaml-cpp)
  find_package(SQLite3 REQUIRED)
  add_library(mav_sqlite3 INTERFACE IMPORTED)
  target_link_libraries(mav_sqlite3 INTERFACE SQLite::SQLite3)
  find_package(Catch2 2 REQUIRED)
  include(Catch)
  set(MAV_HAVE_BENCHMARK OFF)
  if(MAV_BENCHMARKS AND MAV_SANITIZE STREQUAL "" AND NOT MAV_FUZZ)
    find_package(benchmark REQUIRED)
    set(MAV_HAVE_BENCHMARK ON)
  endif()
  set(MAV_HAVE_IMGCODECS ON)
endif()
add_library(mav_opencv INTERFACE)
target_link_libraries(mav_opencv INTERFACE ${OpenCV_LIBS})
target_include_directories(mav_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})

# --- helpers -----------------------------------------------------------------
# Each target's include path is its layer's include root (toolchain/layers.cmake):
# the layer comes from the folder the target is declared in.
include(${CMAKE_CURRENT_LIST_DIR}/layers.cmake)
function(_mav_common target)
  target_compile_options(${target} PRIVATE ${MAV_WARNINGS})
  mav_layer_include(${target})
endfunction()

function(mav_library name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_library(${name} STATIC ${A_SOURCES})
  _mav_common(${name})
  target_link_libraries(${name} PUBLIC ${A_DEPS})
endfunction()

function(mav_executable name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${A_SOURCES})
  _mav_common(${name})
  target_link_libraries(${name} PRIVATE ${A_DEPS})
endfunction()

# Tests labelled "lockfree" also run under ThreadSanitizer: this target builds just them.
add_custom_target(lockfree_tests)
# Every test program and what the tests run (the sanitizer builds build only this).
add_custom_target(all_tests)
# Every libFuzzer target (MAV_FUZZ=ON); scripts/fuzz builds just these.
add_custom_target(fuzzers)

add_library(mav_catch_main OBJECT ${PROJECT_SOURCE_DIR}/tests/catch_main.cpp)
target_link_libraries(mav_catch_main PUBLIC Catch2::Catch2)

# Opt-in: every test file includes catch2/catch.hpp (17,000 lines, about
# 1.3 CPU s to parse per file); with MAV_TEST_PCH=ON it is precompiled once per
# tree, by this target, and every test program reuses it: 0.9 CPU s less per
# test file compiled without ccache, but through ccache a miss also
# preprocesses catch.hpp and hashes the 93 MB .gch, and the saving measured in
# a tree build vanished (docs/benchmarks.md, "CI and build time").
# Off by default: with the precompiled header g++ 12 inlines differently and
# reports false -Warray-bounds errors inside libstdc++ (std::string and
# std::filesystem::path operator+ in posix_serial_port_test.cpp and
# synthetic_flight_test.cpp), which -Werror turns into failed builds.
# The donor has the test programs' warning options, so GCC accepts the header
# (-Winvalid-pch with -Werror fails the build otherwise); ccache caches these
# compiles with CCACHE_SLOPPINESS=pch_defines,time_macros (scripts/build sets it).
option(MAV_TEST_PCH "Precompile catch2/catch.hpp once for all test programs" OFF)
if(MAV_TEST_PCH)
  add_library(mav_catch_pch OBJECT ${PROJECT_SOURCE_DIR}/tests/catch_pch.cpp)
  target_compile_options(mav_catch_pch PRIVATE ${MAV_WARNINGS})
  target_link_libraries(mav_catch_pch PRIVATE Catch2::Catch2)
  target_precompile_headers(mav_catch_pch PRIVATE <catch2/catch.hpp>)
endif()

# ctest starts the tests it expects to be longest first, from the costs a
# previous run left in the tree (Testing/Temporary/CTestCostData.txt). A fresh
# tree has none and runs them in declaration order, and there the Atom's
# longest programs (the HIL flights, 2 min each under qemu) are declared last:
# in a clean clone's CI run (2026-12-18) the two cores had 979 s of qemu tests
# and the stage took 551 s, the last 2 minutes on one core. Their measured
# seconds under qemu-i386 go in as COST (only the order changes; a later run's
# own figures take over).
set(MAV_ATOM_TEST_COSTS
  test_hil_flight 130 test_hil_alloc 123 test_vo_odometer 80
  test_sim_world 110 test_fusion 92 test_vo 75 test_ground_camera_worker 38
  test_integration_fused_flight 37 test_urg_driver 15 test_estimation_loop 10)

# Host: one ctest per test case (catch_discover_tests). Atom: one ctest per
# program, run through qemu (discovery would run every program under qemu at
# build time), or, for a program given ATOM_CASES (Catch test specs, wildcards
# allowed, no commas; every case must be in one, and a spec that matches
# nothing fails), one ctest per spec: a program of several HIL flights is
# 2 minutes a flight under qemu, and split it stays within its TIMEOUT and the
# two cores share it (test_hil_flight's three cases).
# Exit status 4 means skipped (MAV_SKIP, tests/support/skip.hpp).
function(mav_test name)
  cmake_parse_arguments(A "" "TIMEOUT" "SOURCES;DEPS;LABELS;ATOM_CASES" ${ARGN})
  if(NOT A_TIMEOUT)
    set(A_TIMEOUT 300)
  endif()
  add_executable(${name} ${A_SOURCES} $<TARGET_OBJECTS:mav_catch_main>)
  _mav_common(${name})
  if(MAV_TEST_PCH)
    target_precompile_headers(${name} REUSE_FROM mav_catch_pch)
  endif()
  target_link_libraries(${name} PRIVATE Catch2::Catch2 ${A_DEPS})
  add_dependencies(all_tests ${name})
  if("lockfree" IN_LIST A_LABELS)
    add_dependencies(lockfree_tests ${name})
  endif()
  # LABELS only when given: catch_discover_tests flattens the list, and an
  # empty value would make the next key a label.
  # Under qemu a program runs 5-10x slower than on the host, and CI's cores are
  # slower again than this machine's (session 10's CI: the Atom stage 638 s
  # against 462 s here, and test_vo_odometer past its 300 s where it takes 190
  # s here). The timeout is there to catch a hang, so the Atom's is doubled.
  if(CMAKE_CROSSCOMPILING)
    math(EXPR A_TIMEOUT "${A_TIMEOUT} * 2")
  endif()
  set(props TIMEOUT ${A_TIMEOUT} SKIP_RETURN_CODE 4)
  if(A_LABELS)
    list(APPEND props LABELS "${A_LABELS}")
  endif()
  if(CMAKE_CROSSCOMPILING)
    list(FIND MAV_ATOM_TEST_COSTS ${name} cost_at)
    if(cost_at GREATER_EQUAL 0)
      math(EXPR cost_at "${cost_at} + 1")
      list(GET MAV_ATOM_TEST_COSTS ${cost_at} cost)
      list(APPEND props COST ${cost})
    endif()
    if(A_ATOM_CASES)
      set(index 0)
      foreach(spec IN LISTS A_ATOM_CASES)
        math(EXPR index "${index} + 1")
        add_test(NAME "${name}:${index}" COMMAND ${name} --warn NoTests "${spec}")
        set_tests_properties("${name}:${index}" PROPERTIES ${props})
      endforeach()
    else()
      add_test(NAME ${name} COMMAND ${name})
      set_tests_properties(${name} PROPERTIES ${props})
    endif()
  else()
    catch_discover_tests(${name} TEST_PREFIX "${name}: " PROPERTIES ${props})
  endif()
endfunction()

function(mav_benchmark name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  if(MAV_HAVE_BENCHMARK)
    add_executable(${name} ${A_SOURCES})
    _mav_common(${name})
    target_link_libraries(${name} PRIVATE benchmark::benchmark ${A_DEPS})
  endif()
endfunction()

function(mav_fuzzer name)
  cmake_parse_arguments(A "" "" "SOURCES;DEPS" ${ARGN})
  if(MAV_FUZZ)
    add_executable(${name} ${A_SOURCES})
    _mav_common(${name})
    target_link_libraries(${name} PRIVATE ${A_DEPS})
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzzers ${name})
    # scripts/fuzz reads this list: one line "name<TAB>corpus folder" per target.
    file(APPEND ${CMAKE_BINARY_DIR}/fuzzers.tsv.in "${name}\t${CMAKE_CURRENT_SOURCE_DIR}/corpus\n")
  endif()
endfunction()

# Written at the end of the configure step (see the top-level CMakeLists.txt).
function(mav_write_fuzzer_list)
  if(MAV_FUZZ)
    if(EXISTS ${CMAKE_BINARY_DIR}/fuzzers.tsv.in)
      file(RENAME ${CMAKE_BINARY_DIR}/fuzzers.tsv.in ${CMAKE_BINARY_DIR}/fuzzers.tsv)
    else()
      file(WRITE ${CMAKE_BINARY_DIR}/fuzzers.tsv "")
    endif()
  endif()
endfunction()

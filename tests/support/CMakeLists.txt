# Code shared by test programs (not tests themselves).

# Counting replacements of the global allocation functions, and a test case
# that proves they count in the program that links them. An object library,
# so the replacements are linked whether or not a test names them; link it
# only into a program of its own (see allocation_counter.hpp).
add_library(mav_test_allocation_counter OBJECT allocation_counter.cpp allocation_counter_test.cpp)
_mav_common(mav_test_allocation_counter)
target_link_libraries(mav_test_allocation_counter PUBLIC Catch2::Catch2)

# The skip rule (skip.hpp): a program whose test case skipped exits 4, which
# mav_test's SKIP_RETURN_CODE turns into "skipped"; a failing one never does.
add_executable(skip_exit_code_probe skip_exit_code_probe.cpp $<TARGET_OBJECTS:mav_catch_main>)
_mav_common(skip_exit_code_probe)
target_link_libraries(skip_exit_code_probe PRIVATE Catch2::Catch2)
add_dependencies(all_tests skip_exit_code_probe)
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/check_skip_exit_codes_$<CONFIG>.cmake CONTENT
  "set(PROBE \"$<TARGET_FILE:skip_exit_code_probe>\")\nset(EMULATOR \"${CMAKE_CROSSCOMPILING_EMULATOR}\")\ninclude(\"${CMAKE_CURRENT_SOURCE_DIR}/check_skip_exit_codes.cmake\")\n")
add_test(NAME "skip_rule: a skipped case exits 4, a failed one never exits 0 or 4"
  COMMAND ${CMAKE_COMMAND} -P ${CMAKE_CURRENT_BINARY_DIR}/check_skip_exit_codes_$<CONFIG>.cmake)

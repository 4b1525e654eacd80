# Code shared by test programs (not tests themselves).

# Counting replacements of the global allocation functions, and a test case
# that proves they count in the program that links them. An object library,
# so the replacements are linked whether or not a test names them; link it
# only into a program of its own (see allocation_counter.hpp).
add_library(mav_test_allocation_counter OBJECT allocation_counter.cpp allocation_counter_test.cpp)
_mav_common(mav_test_allocation_counter)
target_link_libraries(mav_test_allocation_counter PUBLIC Catch2::Catch2)

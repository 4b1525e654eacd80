#pragma once
// Counting replacements of every global allocation function, for the tests
// that prove a real-time loop body touches no heap.
//
// Usage: give the proof a test program of its own (the replacements are
// global: they count for every test case in that executable) and link it
// with mav_test_allocation_counter, e.g.
//   mav_test(test_loop_alloc SOURCES loop_alloc_test.cpp DEPS mav_loop mav_test_allocation_counter)
// In the test, build everything first (construction may allocate), then put a
// test_support::AllocationCounter around the steps under test and check that
// it saw nothing; a counter can also be restarted from inside a step:
//   test_support::AllocationCounter allocations;   // counts from here, every thread
//   for (...) loop.step();
//   CHECK(allocations.count() == 0);
// Every form is replaced (plain, array, nothrow, aligned, sized delete) and
// all of them go to malloc/free, so ASan (MAV_SANITIZE=address) sees matching
// pairs whoever allocates (Catch2 uses nothrow new). The library also adds a
// test case to the program that proves the counter sees each form there, so
// a proof that counts nothing cannot pass by accident.
#include <cstddef>

namespace test_support {

// Calls of any global operator new (any thread) since the program started.
std::size_t allocations_since_start() noexcept;
// Bytes they asked for.
std::size_t allocated_bytes_since_start() noexcept;

// Counts the allocations made (by any thread) since it was constructed or
// last restarted. Counters nest: each keeps its own starting point.
class AllocationCounter {
 public:
  AllocationCounter() noexcept { restart(); }
  void restart() noexcept {
    start_ = allocations_since_start();
    start_bytes_ = allocated_bytes_since_start();
  }
  std::size_t count() const noexcept { return allocations_since_start() - start_; }
  std::size_t bytes() const noexcept { return allocated_bytes_since_start() - start_bytes_; }

 private:
  std::size_t start_ = 0;
  std::size_t start_bytes_ = 0;
};

}  // namespace test_support

mav_test(test_hal
  SOURCES
    spsc_ring_test.cpp
    triple_buffer_test.cpp
    latency_histogram_test.cpp
    virtual_clock_test.cpp
    rate_executive_test.cpp
    lockstep_schedule_test.cpp
  DEPS mav_hal
  LABELS lockfree)
# Its own program: it replaces the global allocation functions.
mav_test(test_hal_alloc SOURCES rate_executive_alloc_test.cpp DEPS mav_hal mav_test_allocation_counter)
mav_subdirectories(kit posix sim replay)

mav_benchmark(bench_hal SOURCES hal_bench.cpp DEPS mav_hal)
if(MAV_SANITIZE STREQUAL "" AND NOT MAV_FUZZ)
  mav_executable(bench_executive_lateness SOURCES executive_lateness_bench.cpp DEPS mav_hal)
endif()

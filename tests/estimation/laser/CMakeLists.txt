mav_test(test_laser
  SOURCES scan_points_test.cpp scan_matcher_test.cpp laser_odometer_test.cpp mirror_height_test.cpp
  DEPS mav_laser)
mav_test(test_laser_alloc SOURCES laser_alloc_test.cpp DEPS mav_laser mav_test_allocation_counter)
mav_benchmark(bench_laser SOURCES laser_bench.cpp DEPS mav_laser)

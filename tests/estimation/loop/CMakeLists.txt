mav_test(test_estimation_loop
  SOURCES estimator_log_test.cpp estimation_loop_test.cpp laser_odometry_worker_test.cpp log_writer_test.cpp
  DEPS mav_estimation_loop)
mav_test(test_estimation_loop_alloc
  SOURCES estimation_loop_alloc_test.cpp
  DEPS mav_estimation_loop mav_test_allocation_counter)
if(TARGET mav_ground_camera_worker AND TARGET mav_vo_replay)
  mav_test(test_ground_camera_worker SOURCES ground_camera_worker_test.cpp
           DEPS mav_ground_camera_worker mav_vo_replay mav_sim_camera mav_sim_description TIMEOUT 600)
endif()
mav_fuzzer(fuzz_estimator_log SOURCES fuzz_estimator_log.cpp DEPS mav_estimation_loop)
# Prints the cycle's percentiles over a simulated hour with every source on (docs/benchmarks.md).
mav_benchmark(estimation_loop_cycle_bench SOURCES estimation_loop_cycle_bench.cpp DEPS mav_estimation_loop)

mav_test(test_sim_world SOURCES sim_world_test.cpp
  DEPS mav_sim_world mav_sim_description mav_urg mav_asctec mav_ueye mav_hal_video mav_dronecan TIMEOUT 300)
mav_benchmark(bench_sim_world SOURCES sim_world_bench.cpp
  DEPS mav_sim_world mav_sim_description mav_urg mav_asctec mav_ueye mav_hal_video mav_dronecan)

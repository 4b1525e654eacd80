mav_test(test_control_mission
  SOURCES mission_file_test.cpp mission_executive_test.cpp
  DEPS mav_control_mission)
# Its own program: it replaces the global allocation functions.
mav_test(test_control_step_alloc SOURCES control_step_alloc_test.cpp
  DEPS mav_control_mission mav_sim_vehicle mav_test_allocation_counter)
mav_benchmark(control_step_bench SOURCES control_step_bench.cpp DEPS mav_control_mission mav_sim_vehicle)
mav_fuzzer(fuzz_mission SOURCES fuzz_mission.cpp DEPS mav_control_mission)

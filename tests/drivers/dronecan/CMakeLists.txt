mav_test(test_dronecan_codec SOURCES dronecan_codec_test.cpp DEPS mav_dronecan_codec)
mav_test(test_dronecan_node SOURCES dronecan_node_test.cpp
  DEPS mav_dronecan mav_emu_dronecan mav_hal_can mav_test_fake_can_kernel)
mav_fuzzer(fuzz_dronecan SOURCES fuzz_dronecan.cpp DEPS mav_dronecan_codec)
# Regenerates the committed seeds in corpus/ (host only; run by hand).
if(NOT CMAKE_CROSSCOMPILING)
  mav_executable(make_dronecan_seeds SOURCES make_seeds.cpp DEPS mav_emu_dronecan)
endif()
mav_benchmark(dronecan_bench SOURCES dronecan_bench.cpp DEPS mav_dronecan mav_emu_dronecan)
# Its own program: it replaces the global allocation functions.
mav_test(test_dronecan_alloc SOURCES dronecan_alloc_test.cpp DEPS mav_dronecan mav_test_allocation_counter)

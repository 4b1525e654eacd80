mav_test(test_ueye SOURCES exposure_control_test.cpp ueye_camera_test.cpp DEPS mav_ueye mav_hal_video mav_emu_camera)
mav_benchmark(ueye_bench SOURCES ueye_bench.cpp DEPS mav_ueye mav_hal_video mav_emu_camera)
# Its own program: it replaces the global allocation functions.
mav_test(test_ueye_alloc SOURCES ueye_alloc_test.cpp DEPS mav_ueye mav_test_allocation_counter)

mav_test(test_emu_clock SOURCES emulator_clock_test.cpp DEPS mav_hal)
mav_subdirectories(urg asctec dronecan camera)

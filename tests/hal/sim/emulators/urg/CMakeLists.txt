mav_test(test_emu_urg SOURCES urg_emulator_test.cpp DEPS mav_emu_urg mav_sim_serial)

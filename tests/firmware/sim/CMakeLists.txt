# The simulation image's wiring: the simulated sensors the fused flights see.
mav_test(test_firmware_sim_sensors SOURCES sim_sensors_test.cpp DEPS mav_sim_flight)

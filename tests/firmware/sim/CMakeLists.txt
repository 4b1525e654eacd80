# The simulation image's wiring: the simulated sensors the fused flights see.
mav_test(test_firmware_sim_sensors SOURCES sim_sensors_test.cpp DEPS mav_sim_flight)
# Hardware in the loop: the flight image's topology flies the simulated world
# through its real drivers (a short mission, ~30 simulated seconds).
mav_test(test_hil_flight SOURCES hil_flight_test.cpp DEPS mav_hil_flight TIMEOUT 600)
# The fly program's report: byte-identical flight.csv for a seed, the outcome's exit code.
mav_test(test_fly_report SOURCES fly_report_test.cpp DEPS mav_fly_report TIMEOUT 600)

# Closed-loop flights in simulation: the control loop flying the simulated
# vehicle (firmware/sim wiring) on the virtual clock.
mav_test(test_integration_flight SOURCES closed_loop_flight_test.cpp DEPS mav_sim_flight)

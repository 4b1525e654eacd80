# Closed-loop flights in simulation: the control loop flying the simulated
# vehicle (firmware/sim wiring) on the virtual clock.
mav_test(test_integration_flight SOURCES closed_loop_flight_test.cpp DEPS mav_sim_flight)
target_compile_definitions(test_integration_flight PRIVATE
  MAV_MISSIONS_DIR="${PROJECT_SOURCE_DIR}/firmware/missions")
# The same on the fusion's estimate (the estimation loop on simulated sensors):
# five flights of about 40 simulated seconds, ~1 s each on the host.
mav_test(test_integration_fused_flight SOURCES fused_flight_test.cpp DEPS mav_sim_flight TIMEOUT 600)

# The simulation program on the example missions (host: it writes PNGs).
if(TARGET fly_sim)
  add_test(NAME integration_fly_sim_missions
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fly_sim_test.sh $<TARGET_FILE:fly_sim>
                   ${PROJECT_SOURCE_DIR}/firmware/missions)
  set_tests_properties(integration_fly_sim_missions PROPERTIES TIMEOUT 120)
  add_dependencies(all_tests fly_sim)  # the sanitizer trees build only all_tests
endif()

# fly, the hardware-in-the-loop report program (scripts/fly), CI-sized: a short
# hop without the camera (about a second) and the refused bad mission.
if(TARGET fly)
  add_test(NAME integration_fly_report
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fly_test.sh $<TARGET_FILE:fly> ${PROJECT_SOURCE_DIR}/firmware/missions)
  set_tests_properties(integration_fly_report PROPERTIES TIMEOUT 120 LABELS integration)
  add_dependencies(all_tests fly)
endif()

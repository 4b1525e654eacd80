add_test(NAME firmware_onboard_lifecycle
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/onboard_lifecycle_test.sh
                 $<TARGET_FILE:inspection-mav> ${MAV_TARGET} ${PROJECT_SOURCE_DIR}/firmware/missions
                 ${CMAKE_CROSSCOMPILING_EMULATOR})
set_tests_properties(firmware_onboard_lifecycle PROPERTIES TIMEOUT 120)
add_dependencies(all_tests inspection-mav)
if(CMAKE_CROSSCOMPILING)
  add_test(NAME firmware_flight_image_is_static_i386_elf
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/static_elf_test.sh $<TARGET_FILE:inspection-mav>)
endif()
# The vehicle description's reader against good and bad files.
mav_test(test_vehicle_description SOURCES vehicle_description_test.cpp DEPS mav_vehicle_description)
target_compile_definitions(test_vehicle_description PRIVATE
  MAV_PELICAN_YAML="${PROJECT_SOURCE_DIR}/firmware/vehicles/pelican.yaml")
# What the image says about its devices.
mav_test(test_device_watch SOURCES device_watch_test.cpp DEPS mav_topology)
mav_test(test_loop_thread SOURCES loop_thread_test.cpp DEPS mav_firmware_core)
# What the ground link is told each cycle (firmware/ground_link_inputs.hpp).
mav_test(test_ground_link_inputs SOURCES ground_link_inputs_test.cpp DEPS mav_topology mav_ground_link)
# FlightControl's requests and their answers (the ground link's COMMAND_ACK).
mav_test(test_flight_control SOURCES flight_control_test.cpp DEPS mav_topology mav_ground_link mav_sim_serial)
mav_subdirectories(tools sim ground_link)
if(NOT CMAKE_CROSSCOMPILING)
  # The flight image on emulated devices (pseudo-terminals); host only, as it starts the host's binary.
  mav_test(test_flight_image_with_emulators SOURCES flight_image_with_emulators_test.cpp
           DEPS mav_emu_urg mav_emu_asctec mav_vehicle_description LABELS integration TIMEOUT 120)
  target_compile_definitions(test_flight_image_with_emulators PRIVATE MAV_FLIGHT_IMAGE="$<TARGET_FILE:inspection-mav>")
  add_dependencies(test_flight_image_with_emulators inspection-mav)
  # The flight image flies a hop mission in its own process over pseudo-terminals against
  # mav-sim-world (scripts/fly-realtime): took off, reached its waypoint, landed.
  add_test(NAME firmware_flight_image_flies_mission
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flight_image_flies_mission_test.sh
                   $<TARGET_FILE_DIR:inspection-mav> ${PROJECT_SOURCE_DIR}/scripts/fly-realtime
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/hop.json 3.0 2.0)
  # Real time on both sides: run alone, not beside ctest -j's other tests (a stall of ~0.1 s trips the
  # image's position-lost failsafe, firmware/README.md "Real time").
  set_tests_properties(firmware_flight_image_flies_mission PROPERTIES TIMEOUT 120 LABELS integration RUN_SERIAL TRUE
                                                                         SKIP_RETURN_CODE 77)
  # Its drivers see one world go and connect to the next behind the same links.
  add_test(NAME firmware_flight_image_reconnects_to_new_world
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/flight_image_reconnects_to_new_world_test.sh
                   $<TARGET_FILE:inspection-mav> $<TARGET_FILE:mav-sim-world>)
  set_tests_properties(firmware_flight_image_reconnects_to_new_world PROPERTIES TIMEOUT 60 LABELS integration)
  add_dependencies(all_tests mav-sim-world)
endif()
# The capture path (requests, poses, the next frame -> the catalog's worker); a program of its
# own: the allocation counter replaces the global allocation functions.
mav_test(test_capture_link SOURCES capture_link_test.cpp DEPS mav_topology mav_catalog mav_test_allocation_counter)

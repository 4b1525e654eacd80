mav_test(test_ground_link SOURCES ground_link_test.cpp ground_link_mission_test.cpp ground_link_params_test.cpp key_file_test.cpp
         ground_link_serial_test.cpp ground_link_revisit_test.cpp
         DEPS mav_ground_link mav_ground_link_revisit mav_topology mav_vehicle_description mav_sim_serial)
mav_test(test_ground_link_udp_alloc SOURCES ground_link_udp_alloc_test.cpp
         DEPS mav_ground_link mav_ground_link_revisit mav_vehicle_description mav_hal_udp mav_test_allocation_counter)
# The same over a serial radio: the real termios backend on a pseudo-terminal.
mav_test(test_ground_link_serial_alloc SOURCES ground_link_serial_alloc_test.cpp
         DEPS mav_ground_link mav_hal_serial mav_test_allocation_counter)
if(NOT CMAKE_CROSSCOMPILING)
  # The flight image with --gcs against a ground station on 127.0.0.1 (host only: it starts the host's binary).
  mav_test(test_flight_image_ground_link SOURCES flight_image_ground_link_test.cpp
           DEPS mav_ground_link mav_hal_udp mav_hal_serial mav_vehicle_description LABELS integration TIMEOUT 60)
  target_compile_definitions(test_flight_image_ground_link PRIVATE MAV_FLIGHT_IMAGE="$<TARGET_FILE:inspection-mav>")
  add_dependencies(test_flight_image_ground_link inspection-mav)
  # The same image against ArduPilot's node-mavlink as the ground station (installed by scripts/setup).
  add_test(NAME firmware_flight_image_with_node_mavlink_ground_station
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/node_gcs_test.sh $<TARGET_FILE:inspection-mav>)
  set_tests_properties(firmware_flight_image_with_node_mavlink_ground_station PROPERTIES
                       TIMEOUT 150 LABELS integration SKIP_RETURN_CODE 4)
endif()
if(NOT CMAKE_CROSSCOMPILING)
  # node-mavlink flies the real-time simulation (scripts/fly-realtime --gcs): upload, start, hold, resume,
  # land, all signed, the unsigned and replayed copies denied; judged by the world's truth. Real time on
  # both sides: run alone (firmware/README.md "Real time").
  add_test(NAME firmware_node_mavlink_flies_realtime_simulation
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/node_gcs_flight_test.sh $<TARGET_FILE_DIR:inspection-mav>
                   ${PROJECT_SOURCE_DIR}/scripts/fly-realtime ${PROJECT_SOURCE_DIR}/scripts/provision-key
                   ${PROJECT_SOURCE_DIR}/tests/firmware/data/hop.json)
  set_tests_properties(firmware_node_mavlink_flies_realtime_simulation PROPERTIES
                       TIMEOUT 180 LABELS integration RUN_SERIAL TRUE SKIP_RETURN_CODE 4)
endif()

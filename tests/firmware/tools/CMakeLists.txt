# The replay tool's end to end: host only, like the tool. Under qemu it cost
# 164 s of the Atom's CI stage for code that never runs on the Atom; the
# odometer it drives keeps its i686 tests (test_vo_odometer, test_vo, and
# test_ground_camera_worker through mav_vo_replay; docs/benchmarks.md, "CI and build time").
if(TARGET mav_vo_replay AND NOT CMAKE_CROSSCOMPILING)
  mav_test(test_firmware_tools SOURCES vo_replay_end_to_end_test.cpp vo_replay_fast_renderer_test.cpp
           DEPS mav_vo_replay mav_sim_camera mav_sim_description)
endif()
if(TARGET mav_fusion_replay)
  mav_test(test_fusion_replay_plates SOURCES fusion_replay_plates_test.cpp fusion_replay_scoring_test.cpp DEPS mav_fusion_replay)
endif()
mav_test(test_catalog_cli SOURCES catalog_cli_test.cpp DEPS mav_catalog_cli)
mav_test(test_survey_report SOURCES survey_report_test.cpp DEPS mav_catalog_cli mav_vehicle_description)
# Every program against bad arguments: a message and a plain exit status, never an abort.
if(NOT CMAKE_CROSSCOMPILING)
  add_test(NAME firmware_programs_refuse_bad_arguments
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_arguments_test.sh ${CMAKE_BINARY_DIR}/bin
                   ${PROJECT_SOURCE_DIR}/firmware/missions)
  set_tests_properties(firmware_programs_refuse_bad_arguments PROPERTIES TIMEOUT 300)
  foreach(program inspection-mav fusion_replay vo_replay render_sequence replay_hil fly fly_sim mav-sim-world mav-catalog
                  mav-device-emulators mav-hw-check hil_tables)
    if(TARGET ${program})
      add_dependencies(all_tests ${program})
    endif()
  endforeach()
endif()
# The surveyor's report of a flown hop in Debian's Chromium (playwright-core): it loads with no
# console error and every marker's image decodes. Host only (it flies the host's `fly`).
if(NOT CMAKE_CROSSCOMPILING AND TARGET fly)
  add_test(NAME firmware_survey_report_loads_in_chromium
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/report_in_browser_test.sh $<TARGET_FILE:fly>
                   ${CMAKE_CURRENT_SOURCE_DIR}/data/report_hop.json)
  set_tests_properties(firmware_survey_report_loads_in_chromium PROPERTIES TIMEOUT 300 LABELS integration
                                                                             SKIP_RETURN_CODE 4)
endif()
# fusion_replay on a dataset in the wrong sign convention: refused, saying why.
if(NOT CMAKE_CROSSCOMPILING AND TARGET fusion_replay AND TARGET render_sequence)
  add_test(NAME fusion_replay_refuses_an_accelerometer_in_gravitys_sign
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/fusion_replay_wrong_sign_test.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(fusion_replay_refuses_an_accelerometer_in_gravitys_sign PROPERTIES TIMEOUT 300)
endif()
# A failure during the work (a corrupt or truncated frame, a full disk, a camera that stops early):
# a message and a documented status, never an abort.
if(NOT CMAKE_CROSSCOMPILING AND TARGET vo_replay AND TARGET fusion_replay AND TARGET render_sequence)
  add_test(NAME replay_tools_report_failures_during_the_work
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/work_failures_test.sh ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties(replay_tools_report_failures_during_the_work PROPERTIES TIMEOUT 300)
endif()

# The replay tool's end to end: host only, like the tool. Under qemu it cost
# 164 s of the Atom's CI stage for code that never runs on the Atom; the
# odometer it drives keeps its i686 tests (test_vo_odometer, test_vo, and
# test_ground_camera_worker through mav_vo_replay; docs/benchmarks.md, "CI and build time").
if(TARGET mav_vo_replay AND NOT CMAKE_CROSSCOMPILING)
  mav_test(test_firmware_tools SOURCES vo_replay_end_to_end_test.cpp vo_replay_fast_renderer_test.cpp
           DEPS mav_vo_replay mav_sim_camera mav_sim_description)
endif()
mav_test(test_catalog_cli SOURCES catalog_cli_test.cpp DEPS mav_catalog_cli)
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

if(TARGET mav_vo_replay)
  mav_test(test_firmware_tools SOURCES vo_replay_end_to_end_test.cpp vo_replay_fast_renderer_test.cpp
           DEPS mav_vo_replay mav_sim_camera mav_sim_description)
endif()

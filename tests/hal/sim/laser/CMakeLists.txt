mav_test(test_hal_sim_laser
  SOURCES cargo_hold_test.cpp laser_scanner_test.cpp sensor_streams_test.cpp
  DEPS mav_sim_laser mav_replay mav_laser mav_sim_description)

mav_test(test_control_position
  SOURCES reference_generator_test.cpp position_controller_test.cpp low_level_commander_test.cpp
  DEPS mav_control_position)

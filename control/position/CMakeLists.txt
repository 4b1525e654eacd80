# Position control: reference generation and the cascaded position/velocity
# controller. Platform-free (Eigen only).
mav_library(mav_control_position
  SOURCES reference_generator.cpp position_controller.cpp low_level_commander.cpp
  DEPS Eigen3::Eigen mav_kit)

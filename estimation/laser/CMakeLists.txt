# Laser odometry (scan matching) and mirror heights. Platform-free.
mav_library(mav_laser
  SOURCES scan_points.cpp scan_matcher.cpp laser_odometer.cpp mirror_height.cpp
  DEPS Eigen3::Eigen mav_kit)

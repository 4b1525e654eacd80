# Simulated laser scanner in a 3D cargo hold, and the other streams a
# rendered dataset carries beside the camera's (optical tracker, pressure
# height). Eigen and the replay types only.
mav_library(mav_sim_laser SOURCES cargo_hold.cpp laser_scanner.cpp sensor_streams.cpp DEPS Eigen3::Eigen mav_replay mav_kit)

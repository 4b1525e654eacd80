# estimation/vo: the ground-camera visual odometer (platform-free: no threads, no HAL devices).
mav_library(mav_vo
  SOURCES
    floor_geometry.cpp
    planar_motion.cpp
    msac.cpp
    motion_filter.cpp
    grid_feature_tracker.cpp
    image_health.cpp
    gyro_yaw.cpp
    tilt_estimator.cpp
    odometer_config.cpp
    ground_plane_odometer.cpp
  DEPS Eigen3::Eigen mav_opencv mav_kit mav_kit_camera)

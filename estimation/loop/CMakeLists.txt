# The fixed-rate estimation loop around the fusion, and the estimator log.
mav_library(mav_estimation_loop
  SOURCES estimator_log.cpp estimation_loop.cpp laser_odometry_worker.cpp log_writer.cpp
  DEPS mav_fusion)
if(TARGET mav_vo)
  # The ground-camera odometer's outputs as fusion inputs.
  mav_library(mav_vo_input SOURCES vo_input.cpp DEPS mav_fusion mav_vo)
  # The camera thread's side: frames + forwarded attitude/IMU/height -> increments.
  mav_library(mav_ground_camera_worker SOURCES ground_camera_worker.cpp DEPS mav_vo_input mav_hal)
endif()

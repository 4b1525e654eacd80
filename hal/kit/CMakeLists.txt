# hal/kit: the small shared pieces every layer may use. Includes nothing of
# ours but hal/time.hpp; Eigen only.
# The camera model (pinhole + radial-tangential) of the odometer, the dataset
# readers and the simulated camera.
mav_library(mav_kit_camera SOURCES camera_model.cpp DEPS Eigen3::Eigen)

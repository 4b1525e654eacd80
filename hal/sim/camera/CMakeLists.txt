# Simulated ground camera: a textured floor rendered through pinhole +
# radial-tangential distortion, and the synthetic flights the sequences follow.
mav_library(mav_sim_camera SOURCES floor_renderer.cpp synthetic_flight.cpp sequence.cpp DEPS Eigen3::Eigen mav_opencv mav_replay mav_kit_camera)

# Simulated ground camera: a textured floor rendered through pinhole +
# radial-tangential distortion, and the synthetic flights the sequences follow.
mav_library(mav_sim_camera SOURCES floor_renderer.cpp fast_floor_renderer.cpp synthetic_flight.cpp sequence.cpp DEPS Eigen3::Eigen mav_opencv mav_replay mav_kit mav_kit_camera)
# The fast renderer's per-pixel loops are written for the vectoriser: -O3
# turns it on fully, and -fno-trapping-math lets it if-convert the clamps and
# selects (no result changes; nothing here reads the floating-point flags).
set_source_files_properties(fast_floor_renderer.cpp PROPERTIES COMPILE_OPTIONS "-O3;-fno-trapping-math")

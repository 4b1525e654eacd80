# An emulated V4L2 camera (the uEye) behind the V4L2 backend's system-call seam.
mav_library(mav_emu_camera SOURCES v4l2_camera_emulator.cpp DEPS mav_hal)

# The uEye ground camera through hal::VideoDevice: zero-copy frames, auto exposure, stall recovery.
mav_library(mav_ueye SOURCES exposure_control.cpp ueye_camera.cpp DEPS mav_hal mav_kit Threads::Threads)

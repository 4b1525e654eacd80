# V4L2 backend of hal::VideoDevice, over a system-call seam (video_syscalls.hpp).
mav_library(mav_hal_video SOURCES v4l2_video_device.cpp DEPS mav_hal mav_kit)

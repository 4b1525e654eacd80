# SocketCAN backend of hal::CanBus, over a system-call seam (can_syscalls.hpp).
mav_library(mav_hal_can SOURCES socket_can_bus.cpp DEPS mav_hal mav_kit)

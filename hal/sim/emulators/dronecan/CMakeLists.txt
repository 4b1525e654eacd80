# DroneCAN devices and the in-process CAN bus they talk on (simulation and tests).
mav_library(mav_emu_dronecan SOURCES virtual_can_bus.cpp dronecan_device_emulator.cpp DEPS mav_hal mav_kit)

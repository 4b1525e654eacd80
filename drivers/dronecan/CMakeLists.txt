# DroneCAN: a pure codec (fuzzed) and a minimal node over hal::CanBus.
mav_library(mav_dronecan_codec SOURCES dronecan_codec.cpp DEPS mav_hal mav_kit)
mav_library(mav_dronecan SOURCES dronecan_node.cpp DEPS mav_dronecan_codec mav_hal mav_kit Threads::Threads)

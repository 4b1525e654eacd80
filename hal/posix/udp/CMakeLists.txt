# UDP/IPv4 backend of hal::DatagramPort (the base-station link).
mav_library(mav_hal_udp SOURCES udp_port.cpp DEPS mav_hal)

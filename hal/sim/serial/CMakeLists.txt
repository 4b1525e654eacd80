# device_serial.hpp (header only): the device's side of a serial line, as an emulator sees it.
# An in-process serial cable on the clock, for lockstep simulation of the serial drivers.
mav_library(mav_sim_serial SOURCES serial_link.cpp DEPS mav_hal)
# A device of the in-process world carried to another process over a pseudo-terminal (pty_bridge.hpp).
mav_library(mav_sim_pty_bridge SOURCES pty_bridge.cpp DEPS mav_hal_serial mav_hal)

# device_serial.hpp (header only): the device's side of a serial line, as an emulator sees it.
# An in-process serial cable on the clock, for lockstep simulation of the serial drivers.
mav_library(mav_sim_serial SOURCES serial_link.cpp DEPS mav_hal)

# emulator_clock.hpp (header only, on mav_hal): the real-time clock and
# stop-aware sleeps the serial emulators share on a pty; pty_device_serial.hpp
# (header only, on mav_hal_serial): their DeviceSerial on a pty master.

# The line every serial device emulator shares: pty + thread or lockstep, disconnects, stalls.
mav_library(mav_emu_serial_device SOURCES serial_device_emulator.cpp DEPS mav_hal mav_hal_serial mav_sim_serial Threads::Threads)
mav_subdirectories(urg asctec dronecan camera)

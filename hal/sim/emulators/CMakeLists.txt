# emulator_clock.hpp (header only, on mav_hal): the real-time clock and
# stop-aware sleeps the serial emulators share on a pty; pty_device_serial.hpp
# (header only, on mav_hal_serial): their DeviceSerial on a pty master.
mav_subdirectories(urg asctec dronecan camera)

# emulator_clock.hpp (header only, on mav_hal): the real-time clock and
# stop-aware sleeps the serial emulators share.
mav_subdirectories(urg asctec dronecan camera)

# Tests of the vehicle backends.
mav_test(test_hal_posix SOURCES realtime_test.cpp DEPS mav_hal)
mav_subdirectories(serial can video usb udp)

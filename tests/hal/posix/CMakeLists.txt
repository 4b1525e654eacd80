# Tests of the vehicle backends.
mav_subdirectories(serial can video usb)

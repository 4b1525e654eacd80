# Vehicle backends of the device interfaces (the clock and real-time set-up are in hal/CMakeLists.txt).
mav_subdirectories(serial can video usb udp)

mav_test(test_hal_usb SOURCES libusb_usb_bus_test.cpp DEPS mav_hal_usb)

# libusb + sysfs backend of hal::UsbBus, over a libusb seam (libusb_api.hpp).
mav_library(mav_hal_usb SOURCES libusb_usb_bus.cpp DEPS mav_libusb mav_kit)

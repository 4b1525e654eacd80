#pragma once
// The libusb calls the USB backend makes, behind one interface, so that it is
// testable without usbfs (this build machine's kernel has no USB). Each call
// has libusb's contract (LIBUSB_ERROR_* codes).
#include <libusb.h>

#include <cstdint>
#include <sys/types.h>

namespace hal::posix {

class LibusbApi {
 public:
  virtual ~LibusbApi() = default;
  virtual int init(libusb_context** ctx) = 0;
  virtual void exit(libusb_context* ctx) = 0;
  virtual ssize_t get_device_list(libusb_context* ctx, libusb_device*** list) = 0;
  virtual void free_device_list(libusb_device** list, int unref_devices) = 0;
  virtual int get_device_descriptor(libusb_device* dev, libusb_device_descriptor* desc) = 0;
  virtual std::uint8_t get_bus_number(libusb_device* dev) = 0;
  virtual std::uint8_t get_device_address(libusb_device* dev) = 0;
  virtual int get_port_numbers(libusb_device* dev, std::uint8_t* numbers, int len) = 0;
  virtual int open(libusb_device* dev, libusb_device_handle** handle) = 0;
  virtual void close(libusb_device_handle* handle) = 0;
  virtual int reset_device(libusb_device_handle* handle) = 0;
};

// The real libusb.
LibusbApi& system_libusb() noexcept;

}  // namespace hal::posix

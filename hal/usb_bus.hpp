#pragma once
// The USB bus as the start-up code sees it: find a device by vendor/product
// id, map it to the device nodes its drivers created (the URG is a CDC-ACM
// /dev/ttyACMx, the uEye a V4L2 /dev/videoX), and reset a device that stopped
// answering (it re-enumerates; its nodes may get new names). Backend: libusb
// plus sysfs (hal/posix/usb/libusb_usb_bus.hpp).
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "hal/kit/result.hpp"

namespace hal {

inline constexpr std::uint16_t kHokuyoVendorId = 0x15D1;  // Hokuyo Automatic Co., Ltd.
inline constexpr std::uint16_t kUrg04lxProductId = 0x0000; // URG-04LX-UG01 (CDC-ACM)
inline constexpr std::uint16_t kIdsVendorId = 0x1409;     // IDS Imaging (uEye)
inline constexpr std::uint32_t kAnyProduct = 0x10000;      // matches every product of the vendor

struct UsbDevice {
  std::uint16_t vendor_id = 0;
  std::uint16_t product_id = 0;
  std::uint8_t bus = 0;
  std::uint8_t address = 0;
  std::string port_path;  // the kernel's name for it, "<bus>-<port>[.<port>...]", e.g. "1-1.2"
};

// Failures are hal::kit::Error (hal/kit/result.hpp) naming the device (its
// ids, or its bus, address and port) and the libusb error:
//   not_found    no /dev node for the device (device_nodes), LIBUSB_ERROR_NOT_FOUND
//   unavailable  the device is gone (LIBUSB_ERROR_NO_DEVICE), busy, or not supported
//   io           LIBUSB_ERROR_ACCESS (no permission) and any other failure
class UsbBus {
 public:
  virtual ~UsbBus() = default;
  // Every attached device with that vendor id and product id (or kAnyProduct).
  virtual kit::Status find(std::uint16_t vendor_id, std::uint32_t product_id, std::vector<UsbDevice>& out) = 0;
  // The /dev nodes of the device's interfaces (tty and video4linux), sorted.
  virtual kit::Status device_nodes(const UsbDevice& device, std::vector<std::string>& nodes) = 0;
  // A USB port reset; afterwards find() the device again.
  virtual kit::Status reset(const UsbDevice& device) = 0;
};

}  // namespace hal

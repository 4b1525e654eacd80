#pragma once
// hal::UsbBus over libusb (enumeration by descriptor, port reset) and sysfs
// (device nodes). libusb is initialised on first use.
#include "hal/posix/usb/libusb_api.hpp"
#include "hal/posix/usb/sysfs_node_mapper.hpp"
#include "hal/usb_bus.hpp"

namespace hal::posix {

class LibusbUsbBus final : public UsbBus {
 public:
  explicit LibusbUsbBus(LibusbApi& api = system_libusb(), SysfsNodeMapper mapper = SysfsNodeMapper{})
      : api_(api), mapper_(std::move(mapper)) {}
  ~LibusbUsbBus() override;
  LibusbUsbBus(const LibusbUsbBus&) = delete;
  LibusbUsbBus& operator=(const LibusbUsbBus&) = delete;

  kit::Status find(std::uint16_t vendor_id, std::uint32_t product_id, std::vector<UsbDevice>& out) override;
  kit::Status device_nodes(const UsbDevice& device, std::vector<std::string>& nodes) override;
  kit::Status reset(const UsbDevice& device) override;

 private:
  // where: "usb" (the library), "VVVV:PPPP" or "usb 1-1.2 (bus 1 address 5)".
  kit::Status ensure_init();
  static kit::Error map(int libusb_error, const char* call, std::string_view where);

  LibusbApi& api_;
  SysfsNodeMapper mapper_;
  libusb_context* ctx_ = nullptr;
  bool initialised_ = false;
};

}  // namespace hal::posix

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

  UsbError find(std::uint16_t vendor_id, std::uint32_t product_id, std::vector<UsbDevice>& out) override;
  UsbError device_nodes(const UsbDevice& device, std::vector<std::string>& nodes) override;
  UsbError reset(const UsbDevice& device) override;

 private:
  UsbError ensure_init();
  static UsbError map(int libusb_error);

  LibusbApi& api_;
  SysfsNodeMapper mapper_;
  libusb_context* ctx_ = nullptr;
  bool initialised_ = false;
};

}  // namespace hal::posix

#include "hal/posix/usb/libusb_usb_bus.hpp"

#include <algorithm>
#include <array>
#include <filesystem>
#include <system_error>

namespace hal::posix {

namespace {

class SystemLibusb final : public LibusbApi {
 public:
  int init(libusb_context** ctx) override { return libusb_init(ctx); }
  void exit(libusb_context* ctx) override { libusb_exit(ctx); }
  ssize_t get_device_list(libusb_context* ctx, libusb_device*** list) override {
    return libusb_get_device_list(ctx, list);
  }
  void free_device_list(libusb_device** list, int unref) override { libusb_free_device_list(list, unref); }
  int get_device_descriptor(libusb_device* dev, libusb_device_descriptor* desc) override {
    return libusb_get_device_descriptor(dev, desc);
  }
  std::uint8_t get_bus_number(libusb_device* dev) override { return libusb_get_bus_number(dev); }
  std::uint8_t get_device_address(libusb_device* dev) override { return libusb_get_device_address(dev); }
  int get_port_numbers(libusb_device* dev, std::uint8_t* numbers, int len) override {
    return libusb_get_port_numbers(dev, numbers, len);
  }
  int open(libusb_device* dev, libusb_device_handle** handle) override { return libusb_open(dev, handle); }
  void close(libusb_device_handle* handle) override { libusb_close(handle); }
  int reset_device(libusb_device_handle* handle) override { return libusb_reset_device(handle); }
};

// The kernel's name of a device: "<bus>-<port>.<port>...".
std::string port_path(std::uint8_t bus, const std::uint8_t* ports, int n) {
  std::string s = std::to_string(bus) + "-";
  for (int i = 0; i < n; ++i) {
    if (i > 0) s += '.';
    s += std::to_string(ports[i]);
  }
  return s;
}

}  // namespace

LibusbApi& system_libusb() noexcept {
  static SystemLibusb api;
  return api;
}

std::vector<std::string> SysfsNodeMapper::nodes(const std::string& port) const {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  std::error_code ec;
  const fs::path devices = fs::path(sysfs_) / "bus" / "usb" / "devices";
  const std::string prefix = port + ":";
  for (const auto& iface : fs::directory_iterator(devices, ec)) {
    const std::string name = iface.path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;  // not one of this device's interfaces
    for (const char* cls : {"tty", "video4linux"}) {
      std::error_code ec2;
      for (const auto& node : fs::directory_iterator(iface.path() / cls, ec2)) {
        out.push_back((fs::path(dev_) / node.path().filename()).string());
      }
    }
    // A usb-serial adapter's port (ftdi_sio, pl2303, ...): <iface>/ttyUSB0/tty/ttyUSB0
    std::error_code ec3;
    for (const auto& port_dir : fs::directory_iterator(iface.path(), ec3)) {
      const std::string child = port_dir.path().filename().string();
      if (child.compare(0, 6, "ttyUSB") != 0) continue;
      std::error_code ec4;
      if (fs::is_directory(port_dir.path() / "tty" / child, ec4)) out.push_back((fs::path(dev_) / child).string());
    }
  }
  std::sort(out.begin(), out.end());
  return out;
}

LibusbUsbBus::~LibusbUsbBus() {
  if (initialised_) api_.exit(ctx_);
}

UsbError LibusbUsbBus::map(int e) {
  switch (e) {
    case LIBUSB_SUCCESS: return UsbError::ok;
    case LIBUSB_ERROR_ACCESS: return UsbError::access;
    case LIBUSB_ERROR_NO_DEVICE: return UsbError::no_device;
    case LIBUSB_ERROR_NOT_FOUND: return UsbError::not_found;
    case LIBUSB_ERROR_BUSY: return UsbError::busy;
    case LIBUSB_ERROR_NOT_SUPPORTED: return UsbError::not_supported;
    default: return UsbError::io;
  }
}

UsbError LibusbUsbBus::ensure_init() {
  if (initialised_) return UsbError::ok;
  const int e = api_.init(&ctx_);
  if (e != LIBUSB_SUCCESS) return map(e);
  initialised_ = true;
  return UsbError::ok;
}

UsbError LibusbUsbBus::find(std::uint16_t vendor_id, std::uint32_t product_id, std::vector<UsbDevice>& out) {
  out.clear();
  if (const UsbError e = ensure_init(); e != UsbError::ok) return e;
  libusb_device** list = nullptr;
  const ssize_t n = api_.get_device_list(ctx_, &list);
  if (n < 0) return map(static_cast<int>(n));
  for (ssize_t i = 0; i < n; ++i) {
    libusb_device_descriptor d{};
    if (api_.get_device_descriptor(list[i], &d) != LIBUSB_SUCCESS) continue;
    if (d.idVendor != vendor_id || (product_id != kAnyProduct && d.idProduct != product_id)) continue;
    std::array<std::uint8_t, 8> ports{};
    const int np = api_.get_port_numbers(list[i], ports.data(), static_cast<int>(ports.size()));
    UsbDevice u;
    u.vendor_id = d.idVendor;
    u.product_id = d.idProduct;
    u.bus = api_.get_bus_number(list[i]);
    u.address = api_.get_device_address(list[i]);
    u.port_path = np > 0 ? port_path(u.bus, ports.data(), np) : "usb" + std::to_string(u.bus);  // a root hub
    out.push_back(std::move(u));
  }
  api_.free_device_list(list, 1);
  return UsbError::ok;
}

UsbError LibusbUsbBus::device_nodes(const UsbDevice& device, std::vector<std::string>& nodes) {
  nodes = mapper_.nodes(device.port_path);
  return nodes.empty() ? UsbError::not_found : UsbError::ok;
}

UsbError LibusbUsbBus::reset(const UsbDevice& device) {
  if (const UsbError e = ensure_init(); e != UsbError::ok) return e;
  libusb_device** list = nullptr;
  const ssize_t n = api_.get_device_list(ctx_, &list);
  if (n < 0) return map(static_cast<int>(n));
  UsbError result = UsbError::no_device;  // not on the bus (any more)
  for (ssize_t i = 0; i < n; ++i) {
    if (api_.get_bus_number(list[i]) != device.bus || api_.get_device_address(list[i]) != device.address) continue;
    libusb_device_handle* h = nullptr;
    const int o = api_.open(list[i], &h);
    if (o != LIBUSB_SUCCESS) {
      result = map(o);
      break;
    }
    const int r = api_.reset_device(h);
    // NOT_FOUND: the device re-enumerated as a new one, which is what a reset may do.
    result = (r == LIBUSB_SUCCESS || r == LIBUSB_ERROR_NOT_FOUND) ? UsbError::ok : map(r);
    api_.close(h);
    break;
  }
  api_.free_device_list(list, 1);
  return result;
}

}  // namespace hal::posix

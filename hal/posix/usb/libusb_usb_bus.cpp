#include "hal/posix/usb/libusb_usb_bus.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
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

// "usb 1-1.2 (bus 1 address 5)": the device as errors name it.
std::string where(const UsbDevice& d) {
  return "usb " + d.port_path + " (bus " + std::to_string(d.bus) + " address " + std::to_string(d.address) + ")";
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

kit::Error LibusbUsbBus::map(int e, const char* call, std::string_view where) {
  kit::Errc code = kit::Errc::io;  // ACCESS and the rest
  const char* name = "LIBUSB_ERROR_OTHER";
  switch (e) {
    case LIBUSB_ERROR_IO: name = "LIBUSB_ERROR_IO"; break;
    case LIBUSB_ERROR_INVALID_PARAM: name = "LIBUSB_ERROR_INVALID_PARAM"; break;
    case LIBUSB_ERROR_ACCESS: name = "LIBUSB_ERROR_ACCESS"; break;
    case LIBUSB_ERROR_NO_DEVICE: code = kit::Errc::unavailable, name = "LIBUSB_ERROR_NO_DEVICE"; break;
    case LIBUSB_ERROR_NOT_FOUND: code = kit::Errc::not_found, name = "LIBUSB_ERROR_NOT_FOUND"; break;
    case LIBUSB_ERROR_BUSY: code = kit::Errc::unavailable, name = "LIBUSB_ERROR_BUSY"; break;
    case LIBUSB_ERROR_TIMEOUT: code = kit::Errc::timeout, name = "LIBUSB_ERROR_TIMEOUT"; break;
    case LIBUSB_ERROR_NO_MEM: name = "LIBUSB_ERROR_NO_MEM"; break;
    case LIBUSB_ERROR_NOT_SUPPORTED: code = kit::Errc::unavailable, name = "LIBUSB_ERROR_NOT_SUPPORTED"; break;
    default: break;
  }
  char reason[96];
  std::snprintf(reason, sizeof reason, "%s: %s (%d)", call, name, e);
  return kit::Error(code, where, 0, reason);
}

kit::Status LibusbUsbBus::ensure_init() {
  if (initialised_) return {};
  const int e = api_.init(&ctx_);
  if (e != LIBUSB_SUCCESS) return map(e, "libusb_init", "usb");
  initialised_ = true;
  return {};
}

kit::Status LibusbUsbBus::find(std::uint16_t vendor_id, std::uint32_t product_id, std::vector<UsbDevice>& out) {
  out.clear();
  if (kit::Status s = ensure_init(); !s) return s;
  libusb_device** list = nullptr;
  const ssize_t n = api_.get_device_list(ctx_, &list);
  if (n < 0) {
    char ids[16];
    std::snprintf(ids, sizeof ids, "%04x:%04x", vendor_id, static_cast<unsigned>(product_id & 0xFFFFu));
    return map(static_cast<int>(n), "libusb_get_device_list", ids);
  }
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
  return {};
}

kit::Status LibusbUsbBus::device_nodes(const UsbDevice& device, std::vector<std::string>& nodes) {
  nodes = mapper_.nodes(device.port_path);
  if (nodes.empty()) return kit::Error(kit::Errc::not_found, where(device), 0, "no tty or video4linux node in sysfs");
  return {};
}

kit::Status LibusbUsbBus::reset(const UsbDevice& device) {
  if (kit::Status s = ensure_init(); !s) return s;
  libusb_device** list = nullptr;
  const ssize_t n = api_.get_device_list(ctx_, &list);
  if (n < 0) return map(static_cast<int>(n), "libusb_get_device_list", where(device));
  // Not on the bus (any more) unless found below.
  kit::Status result = kit::Error(kit::Errc::unavailable, where(device), 0, "not on the bus");
  for (ssize_t i = 0; i < n; ++i) {
    if (api_.get_bus_number(list[i]) != device.bus || api_.get_device_address(list[i]) != device.address) continue;
    libusb_device_handle* h = nullptr;
    const int o = api_.open(list[i], &h);
    if (o != LIBUSB_SUCCESS) {
      result = map(o, "libusb_open", where(device));
      break;
    }
    const int r = api_.reset_device(h);
    // NOT_FOUND: the device re-enumerated as a new one, which is what a reset may do.
    if (r == LIBUSB_SUCCESS || r == LIBUSB_ERROR_NOT_FOUND) {
      result = {};
    } else {
      result = map(r, "libusb_reset_device", where(device));
    }
    api_.close(h);
    break;
  }
  api_.free_device_list(list, 1);
  return result;
}

}  // namespace hal::posix

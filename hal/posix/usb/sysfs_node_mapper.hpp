#pragma once
// Maps a USB device (by its kernel name, "1-1.2") to the device nodes that
// its interfaces' drivers created, from sysfs:
//   <sysfs>/bus/usb/devices/1-1.2:1.0/tty/ttyACM0            -> <dev>/ttyACM0
//   <sysfs>/bus/usb/devices/1-1.2:1.0/video4linux/video0     -> <dev>/video0
//   <sysfs>/bus/usb/devices/1-1.2:1.0/ttyUSB0/tty/ttyUSB0    -> <dev>/ttyUSB0 (a usb-serial adapter)
// Both roots are configurable so tests use a fake tree.
#include <string>
#include <vector>

namespace hal::posix {

class SysfsNodeMapper {
 public:
  explicit SysfsNodeMapper(std::string sysfs_root = "/sys", std::string dev_root = "/dev")
      : sysfs_(std::move(sysfs_root)), dev_(std::move(dev_root)) {}
  // Sorted node paths; empty when the device has none (or is not there).
  std::vector<std::string> nodes(const std::string& port_path) const;

 private:
  std::string sysfs_;
  std::string dev_;
};

}  // namespace hal::posix

#pragma once
// What the operator is told about the devices: the main thread looks at every
// driver's common snapshot (drivers/driver_status.hpp) a few times a second
// and says at once, by name, path and reason, when a device goes down or comes
// up, and when new faults or rejected bytes appear (a repeating fault is
// summed up at most every `repeat_s`). It also keeps which of the required
// devices answer, for the preflight ("required device urg down") and for the
// image's --check.
//
// Main thread only; allocates (it builds text). The drivers keep retrying on
// their own: this only reports.
#include <cstdint>
#include <string>
#include <vector>

#include "drivers/driver_status.hpp"
#include "hal/time.hpp"

namespace firmware {

struct DeviceWatchConfig {
  double repeat_s = 5.0;  // a fault that keeps counting is reported again at most this often
};

class DeviceWatch {
 public:
  explicit DeviceWatch(DeviceWatchConfig cfg = {}) : cfg_(cfg) {}

  // A device to watch: its driver's name, the path it opens, whether the
  // mission may not start without it. Returns its index.
  std::size_t add(std::string name, std::string path, bool required);

  // One look at device i's snapshot; appends what changed, one line each
  // (without the program's prefix).
  void update(std::size_t i, hal::TimeNs now, const drivers::DriverStatus& s, std::vector<std::string>& lines);

  std::size_t size() const noexcept { return devices_.size(); }
  const std::string& name(std::size_t i) const { return devices_[i].name; }
  bool required(std::size_t i) const { return devices_[i].required; }
  // Connected and delivering now (for the preflight).
  bool up(std::size_t i) const { return devices_[i].up; }
  // Has answered at least once since the start (connected with a message).
  bool answered(std::size_t i) const { return devices_[i].answered; }
  // One bit per required device that is not up (bit i: device i).
  std::uint32_t missing_mask() const;
  // "urg (open failed), camera (never answered)"; empty when none is missing.
  std::string missing() const;
  // The required devices that have not answered once since the start, with
  // their path and the last reason ("urg (/dev/ttyACM0: open failed)", "camera
  // (/dev/video0: never answered)"); empty when every one did. A run that ends
  // with one exits kExitDeviceNeverAnswered (firmware/README.md).
  std::string never_answered() const;

 private:
  struct Device {
    std::string name, path;
    bool required = false;
    bool seen = false;  // a snapshot came
    bool up = false, answered = false;
    std::uint64_t faults = 0, codec = 0;           // totals last reported
    hal::TimeNs last_report = 0;
    std::string last_reason;                       // the fault that counted last
  };
  DeviceWatchConfig cfg_;
  std::vector<Device> devices_;
};

}  // namespace firmware

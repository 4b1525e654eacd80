// What the image tells the operator about its devices, from the drivers' snapshots.
#include <catch2/catch.hpp>
#include <cerrno>

#include "firmware/device_watch.hpp"

using firmware::DeviceWatch;

namespace {
drivers::DriverStatus snapshot(bool connected, std::uint64_t published, std::uint64_t open_failed,
                               std::uint64_t bad_sum = 0, std::uint32_t connects = 1) {
  drivers::DriverStatus s;
  s.driver = "urg";
  s.state = connected ? "streaming" : "opening";
  s.connected = connected;
  s.connects = connects;
  s.published = published;
  s.faults[0] = {"open failed", open_failed};
  s.faults[1] = {"scan stall", 0};
  s.fault_count = 2;
  s.codec_errors[0] = {"bad data sum", bad_sum};
  s.codec_error_count = 1;
  return s;
}
bool has(const std::vector<std::string>& lines, const std::string& text) {
  for (const auto& l : lines)
    if (l.find(text) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST_CASE("a device that cannot be opened is reported at once by name, path and reason, then at most every 5 s") {
  DeviceWatch w;
  w.add("urg", "/dev/ttyACM0", true);
  std::vector<std::string> lines;
  w.update(0, hal::kNsPerMs, snapshot(false, 0, 1), lines);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0] == "device urg (/dev/ttyACM0) down: faults open failed 1");
  lines.clear();
  w.update(0, hal::kNsPerS, snapshot(false, 0, 8), lines);  // still failing, 1 s later: quiet
  CHECK(lines.empty());
  w.update(0, 6 * hal::kNsPerS, snapshot(false, 0, 40), lines);  // 5 s on: the sum so far
  REQUIRE(lines.size() == 1);
  CHECK(lines[0] == "device urg (/dev/ttyACM0) down: faults open failed 40");
  CHECK(w.missing_mask() == 1u);
  CHECK(w.missing() == "urg (open failed)");
  CHECK_FALSE(w.answered(0));
}

TEST_CASE("a device that cannot be opened is reported with the system's reason when the driver has one") {
  DeviceWatch w;
  w.add("asctec", "/dev/nonexistent", true);
  std::vector<std::string> lines;
  drivers::DriverStatus s = snapshot(false, 0, 1);
  s.last_errno = ENOENT;
  w.update(0, hal::kNsPerMs, s, lines);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0] == "device asctec (/dev/nonexistent) down: faults open failed 1 (No such file or directory)");
}

TEST_CASE("a device coming up, rejecting bytes and going down is said each time, and a required one gates the start") {
  DeviceWatch w;
  w.add("asctec", "/dev/ttyS0", true);
  w.add("camera", "/dev/video0", false);
  std::vector<std::string> lines;
  w.update(0, 0, snapshot(true, 5, 0), lines);
  w.update(1, 0, snapshot(false, 0, 0), lines);
  CHECK(has(lines, "device asctec (/dev/ttyS0) up: streaming, connected"));
  CHECK(w.missing_mask() == 0u);  // the camera is not required
  CHECK(w.missing().empty());
  lines.clear();
  w.update(0, hal::kNsPerS, snapshot(true, 50, 0, 3), lines);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0] == "device asctec (/dev/ttyS0): rejected bad data sum 3");
  lines.clear();
  w.update(0, 2 * hal::kNsPerS, snapshot(false, 50, 0, 3), lines);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0] == "device asctec (/dev/ttyS0) DOWN: opening; the driver keeps retrying");
  CHECK(w.missing_mask() == 1u);
  CHECK(w.missing() == "asctec (down)");
  CHECK(w.answered(0));
  lines.clear();
  w.update(0, 3 * hal::kNsPerS, snapshot(true, 60, 0, 3, 2), lines);
  CHECK(has(lines, "device asctec (/dev/ttyS0) up: streaming, reconnected (2 connects)"));
  CHECK(w.missing_mask() == 0u);
}

TEST_CASE("the required devices that never answered are named with path and reason and one that went down later is not") {
  DeviceWatch w;
  w.add("asctec", "/dev/ttyS0", true);
  w.add("urg", "/dev/ttyACM0", true);
  w.add("camera", "/dev/video0", false);  // not required: never named
  w.add("dronecan", "can0", true);
  std::vector<std::string> lines;
  CHECK(w.never_answered() == "asctec (/dev/ttyS0: never answered), urg (/dev/ttyACM0: never answered), "
                              "dronecan (can0: never answered)");
  w.update(0, 0, snapshot(true, 5, 0), lines);       // asctec answers
  w.update(1, 0, snapshot(false, 0, 3), lines);      // urg cannot be opened
  w.update(2, 0, snapshot(false, 0, 3), lines);
  w.update(3, 0, snapshot(true, 0, 0), lines);       // connected, nothing delivered yet
  CHECK(w.never_answered() == "urg (/dev/ttyACM0: open failed), dronecan (can0: never answered)");
  w.update(0, hal::kNsPerS, snapshot(false, 5, 0), lines);  // asctec down again: it did answer
  w.update(1, hal::kNsPerS, snapshot(true, 10, 3), lines);
  w.update(3, hal::kNsPerS, snapshot(true, 1, 0), lines);
  CHECK(w.never_answered().empty());
}

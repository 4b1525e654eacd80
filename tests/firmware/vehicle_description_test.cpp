#include <catch2/catch.hpp>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>

#include "firmware/vehicle_description.hpp"

using firmware::parse_vehicle_description;
using firmware::VehicleDescription;

namespace {

// The file as it is in the tree (the one compiled in is its copy).
std::string pelican_text() {
  std::ifstream f(MAV_PELICAN_YAML);
  REQUIRE(f);
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// The text with `from` replaced by `to` (which must be there once).
std::string edited(const std::string& from, const std::string& to) {
  std::string t = pelican_text();
  const auto at = t.find(from);
  REQUIRE(at != std::string::npos);
  REQUIRE(t.find(from, at + 1) == std::string::npos);
  return t.replace(at, from.size(), to);
}

int line_of(const std::string& text, const std::string& what) {
  const auto at = text.find(what);
  REQUIRE(at != std::string::npos);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
}

// Refused with an error on `line` whose message contains `words`.
void refused(const std::string& text, int line, const std::string& words) {
  const auto r = parse_vehicle_description(text, "pelican.yaml");
  REQUIRE_FALSE(r.ok());
  INFO(r.error().message());
  CHECK(r.error().where() == "pelican.yaml");
  CHECK(r.error().line() == line);
  CHECK(r.error().message().find(words) != std::string::npos);
}

}  // namespace

TEST_CASE("the built-in description is pelican.yaml and reads back from what --print-config prints") {
  const VehicleDescription& v = firmware::builtin_vehicle();
  CHECK(v.name == "pelican");
  const auto from_file = parse_vehicle_description(pelican_text(), "pelican.yaml");
  REQUIRE(from_file.ok());
  CHECK(firmware::vehicle_yaml(from_file.value()).substr(firmware::vehicle_yaml(from_file.value()).find('\n')) ==
        firmware::vehicle_yaml(v).substr(firmware::vehicle_yaml(v).find('\n')));
  const auto again = parse_vehicle_description(firmware::vehicle_yaml(v), "printed");
  REQUIRE(again.ok());
  CHECK(firmware::vehicle_yaml(again.value()).substr(firmware::vehicle_yaml(again.value()).find('\n')) ==
        firmware::vehicle_yaml(v).substr(firmware::vehicle_yaml(v).find('\n')));
  CHECK(again.value().scanner.T_BS.isApprox(v.scanner.T_BS, 0.0));
  CHECK(again.value().camera.calibration.k1 == v.camera.calibration.k1);
}

TEST_CASE("the image's URG configuration and the simulator's scanner come from the same mirror sectors") {
  const VehicleDescription& v = firmware::builtin_vehicle();
  const drivers::urg::UrgDriverConfig u = firmware::urg_config(v);
  CHECK(u.first_step == v.scanner.first_step);
  CHECK(u.mirror_a.first == v.scanner.mirror[0].first);
  CHECK(u.mirror_b.last == v.scanner.mirror[1].last);
  // The image's scans start at the first requested step, the datasets' at step 0: the same steps either way.
  const hal::replay::LaserCalibration image = firmware::laser_calibration(v, v.scanner.first_step, v.scanner.last_step);
  const hal::replay::LaserCalibration sim = firmware::laser_calibration(v, 0, 768);
  CHECK(sim.beams == 769);
  CHECK(image.beams == v.scanner.last_step - v.scanner.first_step + 1);
  for (int k = 0; k < 2; ++k) {
    CHECK(image.mirror[k].first_beam + v.scanner.first_step == sim.mirror[k].first_beam);
    CHECK(image.mirror[k].origin_B == sim.mirror[k].origin_B);
    // On the sector's centre beam, `distance` from the scanner, in the scan plane.
    CHECK((sim.mirror[k].origin_B - v.scanner.T_BS.translation()).norm() == Approx(v.scanner.mirror[k].distance));
  }
  CHECK(image.angle_min == Approx(sim.angle_min + sim.angle_increment * v.scanner.first_step));
  // The two sectors symmetric about straight ahead (step 384).
  CHECK(sim.mirror[0].origin_B.y() == Approx(-sim.mirror[1].origin_B.y()));
}

TEST_CASE("a bad vehicle description is refused naming the key path and its line") {
  const std::string good = pelican_text();
  SECTION("a mirror step outside the requested steps") {
    const std::string t = edited("mirror_a: {first: 44,", "mirror_a: {first: 800,");
    refused(t, line_of(t, "mirror_a:"), "scanner.mirror_a.first: 800 is outside 44..725");
  }
  SECTION("a requested step the URG cannot measure") {
    const std::string t = edited("steps: {first: 44,", "steps: {first: 10,");
    refused(t, line_of(t, "steps:"), "scanner.steps.first: 10 is outside 44..725");
  }
  SECTION("mirror sectors that overlap") {
    const std::string t = edited("mirror_b: {first: 692,", "mirror_b: {first: 70,");
    refused(t, line_of(t, "mirror_b:"), "scanner.mirror_b.first");
  }
  SECTION("an unknown key") {
    const std::string t = edited("  rate_hz: 10 ", "  rate_hz: 10\n  rate: 10 ");
    refused(t, line_of(t, "  rate: 10"), "scanner.rate: unknown key");
  }
  SECTION("a missing key") {
    const std::string t = edited("  capacity_ah: 6.0\n", "");
    refused(t, line_of(t, "  cells:"), "battery.capacity_ah: missing");
  }
  SECTION("a number that is not one") {
    const std::string t = edited("poll_rate_hz: 40", "poll_rate_hz: fast");
    refused(t, line_of(t, "poll_rate_hz"), "autopilot.poll_rate_hz: 'fast' is not a number");
  }
  SECTION("an integer that is not one") {
    const std::string t = edited("  cells: 3", "  cells: 3.5");
    refused(t, line_of(t, "  cells:"), "battery.cells: '3.5' is not an integer");
  }
  SECTION("a sign of zero") {
    const std::string t = edited("signs: {roll: -1,", "signs: {roll: 0,");
    refused(t, line_of(t, "signs:"), "autopilot.signs.roll");
  }
  SECTION("thrust beyond the wire range") {
    const std::string t = edited("thrust_units_at_full: 4095", "thrust_units_at_full: 5000");
    refused(t, line_of(t, "thrust_units_at_full"), "outside 1..4095");
  }
  SECTION("a mounting that is not a rotation") {
    const std::string t = edited("rotation: [[0, -1, 0], [-1, 0, 0], [0, 0, -1]]", "rotation: [[0, -1, 0], [-1, 0, 0], [0, 0, 1]]");
    refused(t, line_of(t, "rotation: [[0, -1, 0]"), "camera.T_BS.rotation: is not a rotation");
  }
  SECTION("a mirror direction that is not unit") {
    const std::string t = edited("distance: 0.05, direction: [0, 0, -1]}     # right", "distance: 0.05, direction: [0, 0, -0.5]}  # right");
    refused(t, line_of(t, "mirror_a:"), "scanner.mirror_a.direction: must be a unit vector");
  }
  SECTION("a focal length that is not positive") {
    const std::string t = edited("intrinsics: [458.654,", "intrinsics: [-458.654,");
    refused(t, line_of(t, "intrinsics:"), "camera.intrinsics[0]");
  }
  SECTION("battery voltages out of order") {
    const std::string t = edited("critical_v: 10.4", "critical_v: 11.0");
    refused(t, line_of(t, "critical_v"), "battery.critical_v: 11.0 is outside 9..10.8");
  }
  SECTION("a list of the wrong length") {
    const std::string t = edited("translation: [0.0, 0.0, 0.05]", "translation: [0.0, 0.05]");
    refused(t, line_of(t, "translation: [0.0, 0.05]"), "scanner.T_BS.translation: must be a list of 3 numbers");
  }
  SECTION("not YAML at all") {
    const std::string t = edited("name: pelican", "name: [pelican");
    const auto r = parse_vehicle_description(t, "pelican.yaml");
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().reason().find("not YAML") != std::string::npos);
    CHECK(r.error().line() > 0);
  }
  SECTION("a file that is not there") {
    const auto r = firmware::read_vehicle_description("/nonexistent/pelican.yaml");
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message().find("/nonexistent/pelican.yaml") != std::string::npos);
  }
}

TEST_CASE("the hold's reference point is read, printed back, optional, and range-checked") {
  const VehicleDescription& v = firmware::builtin_vehicle();
  REQUIRE(v.reference.has_value());
  CHECK(v.reference->latitude_deg == 53.5402);
  CHECK(v.reference->longitude_deg == 9.9686);
  CHECK(v.reference->altitude_m == 2.0);
  const auto again = parse_vehicle_description(firmware::vehicle_yaml(v), "printed");
  REQUIRE(again.ok());
  REQUIRE(again.value().reference.has_value());
  CHECK(again.value().reference->latitude_deg == v.reference->latitude_deg);
  const std::string text = pelican_text();
  const std::string without = text.substr(0, text.find("\nreference:") + 1);
  const auto none = parse_vehicle_description(without, "pelican.yaml");
  REQUIRE(none.ok());
  CHECK_FALSE(none.value().reference.has_value());
  std::string polar = text;
  polar.replace(polar.find("latitude_deg: 53.5402"), 21, "latitude_deg: 89.9000");
  refused(polar, line_of(polar, "latitude_deg:"), "reference.latitude_deg: 89.9000 is outside -85..85");
}

TEST_CASE("the flight section gives the armed-idle timeout and the default take-off height to the executive") {
  const VehicleDescription& v = firmware::builtin_vehicle();
  CHECK(v.flight.armed_idle_timeout_s == 10.0);
  CHECK(v.flight.default_takeoff_height == 1.5);
  const auto again = parse_vehicle_description(firmware::vehicle_yaml(v), "printed");
  REQUIRE(again.ok());
  CHECK(again.value().flight.armed_idle_timeout_s == v.flight.armed_idle_timeout_s);
  CHECK(again.value().flight.default_takeoff_height == v.flight.default_takeoff_height);
  // Other values reach the executive (and the battery's thresholds its failsafe), nothing else changes.
  const auto other = parse_vehicle_description(
      edited("  armed_idle_timeout_s: 10\n  default_takeoff_height: 1.5",
             "  armed_idle_timeout_s: 25\n  default_takeoff_height: 2.25"),
      "pelican.yaml");
  REQUIRE(other.ok());
  control::ExecutiveConfig c;
  c.min_height = 0.7;
  firmware::apply_vehicle(other.value(), c);
  CHECK(c.armed_idle_timeout_s == 25.0);
  CHECK(c.default_takeoff_height == 2.25);
  CHECK(c.failsafe.battery_low_v == other.value().battery.low_v);
  CHECK(c.failsafe.battery_critical_v == other.value().battery.critical_v);
  CHECK(c.min_height == 0.7);
  // The ground station's parameter list shows them (read-only).
  bool idle = false, height = false;
  for (const firmware::LinkParameter& p : firmware::vehicle_parameters(other.value())) {
    const std::string id(p.id.data(), strnlen(p.id.data(), p.id.size()));
    if (id == "FLT_IDLE_DISARM") idle = p.value == 25.0f && p.read_only;
    if (id == "FLT_TAKEOFF_ALT") height = p.value == 2.25f && p.read_only;
  }
  CHECK(idle);
  CHECK(height);
}

TEST_CASE("a bad flight section is refused naming the field and its line") {
  SECTION("an armed-idle timeout of never") {
    const std::string t = edited("armed_idle_timeout_s: 10", "armed_idle_timeout_s: 0");
    refused(t, line_of(t, "armed_idle_timeout_s:"), "flight.armed_idle_timeout_s: 0 is outside 1..120");
  }
  SECTION("a take-off height below the executive's lowest") {
    const std::string t = edited("default_takeoff_height: 1.5", "default_takeoff_height: 0.2");
    refused(t, line_of(t, "default_takeoff_height:"), "flight.default_takeoff_height: 0.2 is outside 0.5..20");
  }
  SECTION("a take-off height that is not a number") {
    const std::string t = edited("default_takeoff_height: 1.5", "default_takeoff_height: high");
    refused(t, line_of(t, "default_takeoff_height:"), "flight.default_takeoff_height: 'high' is not a number");
  }
  SECTION("a missing field") {
    const std::string t = edited("  default_takeoff_height: 1.5\n", "");
    refused(t, line_of(t, "  armed_idle_timeout_s:"), "flight.default_takeoff_height: missing");
  }
  SECTION("an unknown field") {
    const std::string t = edited("  default_takeoff_height: 1.5\n", "  default_takeoff_height: 1.5\n  takeoff_speed: 1\n");
    refused(t, line_of(t, "  takeoff_speed:"), "flight.takeoff_speed: unknown key");
  }
  SECTION("no flight section") {
    const std::string t = edited("flight:\n  armed_idle_timeout_s: 10\n  default_takeoff_height: 1.5\n", "");
    const auto r = parse_vehicle_description(t, "pelican.yaml");
    REQUIRE_FALSE(r.ok());
    CHECK(r.error().message().find("flight: missing") != std::string::npos);
  }
}

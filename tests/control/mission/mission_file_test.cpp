#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <string>

#include "control/mission/mission.hpp"

using namespace control;
using Catch::Matchers::Contains;

namespace {
const char* kOurs = R"({
  "format": "inspection-mav-mission", "version": 1,
  "takeoff_height": 1.2, "speed": 0.8,
  "waypoints": [
    {"x": 3, "y": 4, "z": 2, "yaw_deg": 90, "hold_s": 2.5, "capture": true},
    {"x": 5, "y": 4, "z": 2.5}
  ]
})";

std::string plan_with(const std::string& items) {
  return R"({"fileType": "Plan", "groundStation": "QGroundControl", "version": 1,
             "geoFence": {"circles": [], "polygons": [], "version": 2},
             "rallyPoints": {"points": [], "version": 2},
             "mission": {"cruiseSpeed": 15, "hoverSpeed": 5, "firmwareType": 12, "vehicleType": 2, "version": 2,
                         "plannedHomePosition": [0, 0, 0], "items": [)" +
         items + "]}}";
}
std::string item(int command, int frame, const std::string& params) {
  return R"({"type": "SimpleItem", "autoContinue": true, "doJumpId": 1, "command": )" + std::to_string(command) +
         R"(, "frame": )" + std::to_string(frame) + R"(, "params": [)" + params + "]}";
}
}  // namespace

TEST_CASE("our JSON mission parses with every field") {
  const auto r = parse_mission(kOurs);
  REQUIRE(r.ok());
  CHECK(r.value().takeoff_height == 1.2);
  CHECK(r.value().speed == 0.8);
  CHECK(r.value().land);
  REQUIRE(r.value().waypoints.size() == 2);
  const auto& w = r.value().waypoints[0];
  CHECK(w.x == 3);
  CHECK(w.y == 4);
  CHECK(w.z == 2);
  CHECK(w.yaw == Approx(1.5707963));
  CHECK(w.hold_s == 2.5);
  CHECK(w.capture);
  CHECK_FALSE(r.value().waypoints[1].capture);
  CHECK(r.value().waypoints[1].hold_s == 0);
}

TEST_CASE("a QGroundControl .plan in MAV_FRAME_LOCAL_ENU parses take-off, waypoints, capture and land") {
  const std::string plan = plan_with(item(22, 4, "0, 0, 0, null, 0, 0, 1.5") + "," +
                                     item(16, 4, "3, 0, 0, 45, 4, 5, 2") + "," +
                                     item(2000, 2, "0, 0, 1, 0, 0, 0, 0") + "," +
                                     item(178, 2, "1, 0.7, -1, 0, 0, 0, 0") + "," +
                                     item(16, 4, "0, 0, 0, 0, 8, 5, 2") + "," + item(21, 4, "0, 0, 0, 0, 8, 5, 0"));
  const auto r = parse_mission(plan);
  INFO(hal::kit::error_text(r));
  REQUIRE(r.ok());
  CHECK(r.value().takeoff_height == 1.5);
  CHECK(r.value().land);
  CHECK(r.value().speed == 0.7);
  REQUIRE(r.value().waypoints.size() == 2);
  CHECK(r.value().waypoints[0].x == 4);
  CHECK(r.value().waypoints[0].y == 5);
  CHECK(r.value().waypoints[0].z == 2);
  CHECK(r.value().waypoints[0].hold_s == 3);
  CHECK(r.value().waypoints[0].yaw == Approx(0.785398));
  CHECK(r.value().waypoints[0].capture);
  CHECK_FALSE(r.value().waypoints[1].capture);
}

TEST_CASE("a .plan in MAV_FRAME_LOCAL_NED is turned into our z-up frame") {
  const auto r = parse_mission(plan_with(item(22, 1, "0,0,0,0,0,0,-1.5") + "," + item(16, 1, "0,0,0,0,4,-5,-2")));
  INFO(hal::kit::error_text(r));
  REQUIRE(r.ok());
  CHECK(r.value().takeoff_height == 1.5);
  CHECK(r.value().waypoints[0].x == 4);
  CHECK(r.value().waypoints[0].y == 5);
  CHECK(r.value().waypoints[0].z == 2);
  CHECK_FALSE(r.value().land);  // no NAV_LAND item: hold at the end
}

TEST_CASE("bad mission files are rejected with the item and field named") {
  SECTION("not JSON") { CHECK_THAT(hal::kit::error_text(parse_mission("{ nope")), Contains("not valid JSON")); }
  SECTION("unknown format") { CHECK_THAT(hal::kit::error_text(parse_mission(R"({"a": 1})")), Contains("unknown format")); }
  SECTION("our format: a waypoint without z") {
    const auto r = parse_mission(
        R"({"format": "inspection-mav-mission", "version": 1, "takeoff_height": 1, "waypoints": [{"x":1,"y":1,"z":1},{"x":1,"y":2}]})");
    CHECK_FALSE(r.ok());
    CHECK(hal::kit::error_text(r) == "waypoint 1: field 'z': missing");
  }
  SECTION("our format: a string where a number belongs") {
    const auto r = parse_mission(
        R"({"format": "inspection-mav-mission", "version": 1, "takeoff_height": 1, "waypoints": [{"x":1,"y":"two","z":1}]})");
    CHECK(hal::kit::error_text(r) == "waypoint 0: field 'y': must be a number");
  }
  SECTION("our format: capture not a boolean") {
    const auto r = parse_mission(
        R"({"format": "inspection-mav-mission", "version": 1, "takeoff_height": 1, "waypoints": [{"x":1,"y":1,"z":1,"capture":"yes"}]})");
    CHECK(hal::kit::error_text(r) == "waypoint 0: field 'capture': must be true or false");
  }
  SECTION(".plan: a global frame") {
    const auto r = parse_mission(plan_with(item(22, 4, "0,0,0,0,0,0,1") + "," + item(16, 3, "0,0,0,0,47.3,8.5,10")));
    CHECK_THAT(hal::kit::error_text(r), Contains("item 1 (waypoint 0): field 'frame'"));
  }
  SECTION(".plan: an unsupported command") {
    const auto r = parse_mission(plan_with(item(22, 4, "0,0,0,0,0,0,1") + "," + item(20, 2, "0,0,0,0,0,0,0")));
    CHECK_THAT(hal::kit::error_text(r), Contains("item 1 (waypoint 0): field 'command': unsupported MAV_CMD 20"));
  }
  SECTION(".plan: a params array of the wrong size") {
    const auto r = parse_mission(plan_with(item(22, 4, "0,0,0,0,0,1")));
    CHECK_THAT(hal::kit::error_text(r), Contains("item 0 (waypoint 0): field 'params'"));
  }
  SECTION(".plan: no take-off") {
    const auto r = parse_mission(plan_with(item(16, 4, "0,0,0,0,1,1,1")));
    CHECK_THAT(hal::kit::error_text(r), Contains("NAV_TAKEOFF"));
  }
  SECTION(".plan: a complex item") {
    const auto r = parse_mission(plan_with(R"({"type": "ComplexItem", "complexItemType": "survey"})"));
    CHECK_THAT(hal::kit::error_text(r), Contains("item 0 (waypoint 0): field 'type'"));
  }
}

TEST_CASE("validation names the waypoint and field that leave the hold, and accepts a good mission") {
  MissionLimits lim;  // hold 20 x 15 x 12 with a 0.8 m margin
  Mission m = parse_mission(kOurs).value();
  CHECK(validate_mission(m, lim).ok());
  m.waypoints[1].z = 11.5;
  CHECK_THAT(hal::kit::error_text(validate_mission(m, lim)), Contains("waypoint 1: field 'z': 11.5"));
  m.waypoints[1].z = 2;
  m.waypoints[0].x = 19.5;
  CHECK_THAT(hal::kit::error_text(validate_mission(m, lim)), Contains("waypoint 0: field 'x'"));
  m.waypoints[0].x = 3;
  m.waypoints[0].hold_s = -1;
  CHECK_THAT(hal::kit::error_text(validate_mission(m, lim)), Contains("waypoint 0: field 'hold_s'"));
  m.waypoints[0].hold_s = 1;
  m.takeoff_height = 0.1;
  CHECK_THAT(hal::kit::error_text(validate_mission(m, lim)), Contains("field 'takeoff_height'"));
  m.takeoff_height = 1;
  m.speed = 5;
  CHECK_THAT(hal::kit::error_text(validate_mission(m, lim)), Contains("field 'speed'"));
  m.speed = 1;
  m.waypoints.clear();
  CHECK_THAT(hal::kit::error_text(validate_mission(m, lim)), Contains("field 'waypoints'"));
}

TEST_CASE("a typo, an unknown key or an unknown version is refused with the key named") {
  const std::string head = R"({"format": "inspection-mav-mission", "version": 1, "takeoff_height": 1, )";
  SECTION("a waypoint's 'captrue'") {
    const auto r = parse_mission(head + R"("waypoints": [{"x":1,"y":1,"z":1,"captrue":true}]})");
    CHECK_FALSE(r.ok());
    CHECK_THAT(hal::kit::error_text(r), Contains("waypoint 0: field 'captrue': unknown key"));
  }
  SECTION("a waypoint's 'hold' for 'hold_s'") {
    const auto r = parse_mission(head + R"("waypoints": [{"x":1,"y":1,"z":1,"hold":2}]})");
    CHECK_THAT(hal::kit::error_text(r), Contains("waypoint 0: field 'hold': unknown key"));
  }
  SECTION("the mission's 'sped'") {
    const auto r = parse_mission(head + R"("sped": 1, "waypoints": [{"x":1,"y":1,"z":1}]})");
    CHECK_THAT(hal::kit::error_text(r), Contains("mission: field 'sped': unknown key"));
  }
  SECTION("version 2, and no version at all") {
    auto r = parse_mission(
        R"({"format": "inspection-mav-mission", "version": 2, "takeoff_height": 1, "waypoints": [{"x":1,"y":1,"z":1}]})");
    CHECK_THAT(hal::kit::error_text(r), Contains("mission: field 'version': version 2 is not known"));
    r = parse_mission(R"({"format": "inspection-mav-mission", "takeoff_height": 1, "waypoints": [{"x":1,"y":1,"z":1}]})");
    CHECK_THAT(hal::kit::error_text(r), Contains("mission: field 'version': missing"));
  }
  SECTION("a .plan item with a key QGroundControl does not write") {
    const auto r = parse_mission(plan_with(
        R"({"type": "SimpleItem", "command": 22, "frame": 4, "params": [0,0,0,0,0,0,1], "paramz": [1]})"));
    CHECK_THAT(hal::kit::error_text(r), Contains("item 0 (waypoint 0): field 'paramz': unknown key"));
  }
  SECTION("a .plan of another version") {
    std::string p = plan_with(item(22, 4, "0,0,0,0,0,0,1"));
    p.replace(p.find("\"version\": 1"), 12, "\"version\": 3");
    CHECK_THAT(hal::kit::error_text(parse_mission(p)), Contains("plan: field 'version': version 3 is not known"));
  }
  SECTION("QGroundControl's own keys still parse") {
    const auto r = parse_mission(plan_with(
        R"({"type": "SimpleItem", "autoContinue": true, "doJumpId": 1, "command": 22, "frame": 4,
            "AMSLAltAboveTerrain": null, "Altitude": 1, "AltitudeMode": 1, "params": [0,0,0,0,0,0,1]},)" +
        item(16, 4, "0,0,0,0,2,2,1")));
    CHECK(r.ok());
  }
}

TEST_CASE("a JSON error gives its line and column, an oversized or non-regular file is refused before parsing") {
  SECTION("line and column") {
    const auto r = parse_mission("{\n  \"format\": \"inspection-mav-mission\",\n  \"version\": 1,,\n}");
    CHECK_THAT(hal::kit::error_text(r), Contains("not valid JSON: parse error at line 3, column 16"));
  }
  SECTION("more than a megabyte") {
    const std::string big(kMaxMissionBytes + 1, ' ');
    CHECK_THAT(hal::kit::error_text(parse_mission(big)), Contains("too large"));
  }
  SECTION("a directory") { CHECK_THAT(hal::kit::error_text(load_mission_file("/tmp")), Contains("not a regular file")); }
  SECTION("a device that never ends") {
    CHECK_THAT(hal::kit::error_text(load_mission_file("/dev/zero")), Contains("not a regular file"));
  }
  SECTION("a file that is not there") {
    CHECK_THAT(hal::kit::error_text(load_mission_file("/nonexistent/mission.json")), Contains("no such file"));
  }
}

TEST_CASE("a number too large for a double is a JSON error with its place, not an exception (found by fuzz_mission)") {
  const auto r = parse_mission(R"({"format": "inspection-mav-mission", "version": 1, "takeoff_height": 1e999,
                                   "waypoints": []})");
  CHECK_FALSE(r.ok());
  CHECK_THAT(hal::kit::error_text(r), Contains("not valid JSON"));
  CHECK_THAT(hal::kit::error_text(r), Contains("number overflow"));
}

TEST_CASE("a global position projects on the hold through the reference point: x north, y west, z up") {
  const GeoReference ref{53.5, 10.0, 4.0};
  double x = 0, y = 0, z = 0;
  // One arc-second of latitude is about 30.9 m at 53.5 N; of longitude cos(53.5) of 30.9 m.
  REQUIRE(project_global(ref, kFrameGlobal, 53.5 + 1.0 / 3600, 10.0, 6.5, x, y, z));
  CHECK(x == Approx(30.92).margin(0.05));
  CHECK(y == Approx(0).margin(1e-9));
  CHECK(z == Approx(2.5));  // MSL minus the floor's altitude
  REQUIRE(project_global(ref, kFrameGlobalRelativeAlt, 53.5, 10.0 + 1.0 / 3600, 2.5, x, y, z));
  CHECK(x == Approx(0).margin(1e-9));
  CHECK(y == Approx(-18.44).margin(0.05));  // east is -y
  CHECK(z == 2.5);                          // above home = above the floor
  REQUIRE(project_global(ref, kFrameGlobalTerrainAlt, 53.5, 10.0, 1.5, x, y, z));
  CHECK(z == 1.5);
  CHECK_FALSE(project_global(ref, kFrameLocalNed, 53.5, 10.0, 1.5, x, y, z));
  CHECK_FALSE(project_global(ref, kFrameGlobal, std::nan(""), 10.0, 1.5, x, y, z));
  // And back: the inverse of frame 0 to well under a millimetre over the hold.
  double lat = 0, lon = 0, alt = 0;
  geodetic_of(ref, 12.0, -7.0, 3.0, lat, lon, alt);
  REQUIRE(project_global(ref, kFrameGlobal, lat, lon, alt, x, y, z));
  CHECK(x == Approx(12.0).margin(1e-4));
  CHECK(y == Approx(-7.0).margin(1e-4));
  CHECK(z == Approx(3.0).margin(1e-9));
}

TEST_CASE("a QGroundControl plan drawn on the map (frame 3) flies through the reference point, params or coordinate") {
  const GeoReference ref{53.5, 10.0, 4.0};
  double lat = 0, lon = 0, alt = 0;
  geodetic_of(ref, 4.0, -3.0, 0, lat, lon, alt);
  char wp[160];
  std::snprintf(wp, sizeof wp, "3, 0, 0, 90, %.10f, %.10f, 2", lat, lon);
  SECTION("params[4..6]") {
    const std::string plan = plan_with(item(22, 3, "0, 0, 0, null, 0, 0, 1.5") + "," + item(16, 3, wp) + "," +
                                       item(21, 3, "0, 0, 0, null, 0, 0, 0"));
    CHECK_FALSE(parse_mission(plan).ok());  // no reference point: refused, naming the frame
    CHECK_THAT(hal::kit::error_text(parse_mission(plan)), Contains("item 0 (waypoint 0): field 'frame': a global frame needs"));
    const auto r = parse_mission(plan, &ref);
    INFO(hal::kit::error_text(r));
    REQUIRE(r.ok());
    CHECK(r.value().takeoff_height == 1.5);
    REQUIRE(r.value().waypoints.size() == 1);
    CHECK(r.value().waypoints[0].x == Approx(4.0).margin(1e-3));
    CHECK(r.value().waypoints[0].y == Approx(-3.0).margin(1e-3));
    CHECK(r.value().waypoints[0].z == 2.0);
    CHECK(r.value().waypoints[0].hold_s == 3);
    CHECK(r.value().land);
  }
  SECTION("the older coordinate array beside 4 params, frame 0 (above sea level)") {
    char coord[200];
    std::snprintf(coord, sizeof coord,
                  R"({"type": "SimpleItem", "command": 16, "frame": 0, "params": [0, 0, 0, 0], "coordinate": [%.10f, %.10f, 6.5]})",
                  lat, lon);
    const std::string plan = plan_with(item(22, 4, "0, 0, 0, null, 0, 0, 1.5") + "," + coord);
    const auto r = parse_mission(plan, &ref);
    INFO(hal::kit::error_text(r));
    REQUIRE(r.ok());
    REQUIRE(r.value().waypoints.size() == 1);
    CHECK(r.value().waypoints[0].x == Approx(4.0).margin(1e-3));
    CHECK(r.value().waypoints[0].z == Approx(2.5));
  }
  SECTION("a coordinate that is not 3 numbers is refused by name") {
    const std::string plan = plan_with(item(22, 4, "0,0,0,0,0,0,1.5") +
                                       R"(, {"type": "SimpleItem", "command": 16, "frame": 3, "params": [0,0,0,0], "coordinate": [1, 2]})");
    CHECK_THAT(hal::kit::error_text(parse_mission(plan, &ref)), Contains("item 1 (waypoint 0): field 'coordinate'"));
  }
  SECTION("a frame nobody knows is named with its value") {
    const std::string plan = plan_with(item(22, 4, "0,0,0,0,0,0,1.5") + "," + item(16, 7, "0,0,0,0,1,1,1"));
    CHECK_THAT(hal::kit::error_text(parse_mission(plan, &ref)), Contains("item 1 (waypoint 0): field 'frame'"));
    CHECK_THAT(hal::kit::error_text(parse_mission(plan, &ref)), Contains("got 7"));
  }
}

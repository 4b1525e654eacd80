#include "control/mission/mission.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string_view>

namespace control {

namespace {
using nlohmann::json;

constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

std::string where(const std::string& item, const std::string& field, const std::string& what) {
  return item + ": field '" + field + "': " + what;
}

// Empty, or the first key of `obj` not in `known` (a typo like "captrue"
// must not fly a mission without its captures).
std::string unknown_key(const json& obj, std::initializer_list<std::string_view> known, const std::string& item) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (std::string_view k : known) ok = ok || it.key() == k;
    if (!ok) return where(item, it.key(), "unknown key (a typo? known: " + [&] {
                            std::string list;
                            for (std::string_view k : known) list += (list.empty() ? "" : ", ") + std::string(k);
                            return list;
                          }() + ")");
  }
  return {};
}

// The version key must be present and one of those this reader knows.
std::string check_version(const json& obj, const char* key, int expected, const std::string& item) {
  const auto it = obj.find(key);
  if (it == obj.end()) return where(item, key, "missing (this reader knows version " + std::to_string(expected) + ")");
  if (!it->is_number_integer() || it->get<long long>() != expected) {
    return where(item, key, "version " + it->dump() + " is not known (this reader knows " + std::to_string(expected) + ")");
  }
  return {};
}

// Reads an optional finite number; false (and an error) when present but not one.
bool read_number(const json& obj, const char* key, double& out, const std::string& item, std::string& err,
                 bool required) {
  const auto it = obj.find(key);
  if (it == obj.end() || it->is_null()) {
    if (required) {
      err = where(item, key, "missing");
      return false;
    }
    return true;
  }
  if (!it->is_number()) {
    err = where(item, key, "must be a number");
    return false;
  }
  out = it->get<double>();
  if (!std::isfinite(out)) {
    err = where(item, key, "must be finite");
    return false;
  }
  return true;
}

MissionParseResult parse_ours(const json& j) {
  MissionParseResult r;
  const std::string top = "mission";
  r.error = unknown_key(j, {"format", "version", "description", "takeoff_height", "speed", "land", "waypoints"}, top);
  if (r.error.empty()) r.error = check_version(j, "version", 1, top);
  if (!r.error.empty()) return r;
  if (j.contains("description") && !j["description"].is_string()) {
    r.error = where(top, "description", "must be a string");
    return r;
  }
  if (!read_number(j, "takeoff_height", r.mission.takeoff_height, top, r.error, true)) return r;
  if (!read_number(j, "speed", r.mission.speed, top, r.error, false)) return r;
  if (j.contains("land")) {
    if (!j["land"].is_boolean()) {
      r.error = where(top, "land", "must be true or false");
      return r;
    }
    r.mission.land = j["land"].get<bool>();
  }
  const auto it = j.find("waypoints");
  if (it == j.end() || !it->is_array()) {
    r.error = where(top, "waypoints", "missing or not an array");
    return r;
  }
  std::size_t index = 0;
  for (const json& w : *it) {
    const std::string item = "waypoint " + std::to_string(index);
    if (!w.is_object()) {
      r.error = item + ": not an object";
      return r;
    }
    r.error = unknown_key(w, {"x", "y", "z", "yaw_deg", "hold_s", "capture"}, item);
    if (!r.error.empty()) return r;
    Waypoint wp;
    double yaw_deg = 0;
    if (!read_number(w, "x", wp.x, item, r.error, true) || !read_number(w, "y", wp.y, item, r.error, true) ||
        !read_number(w, "z", wp.z, item, r.error, true) || !read_number(w, "yaw_deg", yaw_deg, item, r.error, false) ||
        !read_number(w, "hold_s", wp.hold_s, item, r.error, false)) {
      return r;
    }
    wp.yaw = yaw_deg * kDegToRad;
    if (w.contains("capture")) {
      if (!w["capture"].is_boolean()) {
        r.error = where(item, "capture", "must be true or false");
        return r;
      }
      wp.capture = w["capture"].get<bool>();
    }
    r.mission.waypoints.push_back(wp);
    ++index;
  }
  r.ok = true;
  return r;
}

MissionParseResult parse_plan(const json& j) {
  MissionParseResult r;
  // The keys QGroundControl writes (its .plan file format, version 1).
  r.error = unknown_key(j, {"fileType", "groundStation", "version", "geoFence", "rallyPoints", "mission"}, "plan");
  if (r.error.empty()) r.error = check_version(j, "version", 1, "plan");
  if (!r.error.empty()) return r;
  const auto mission = j.find("mission");
  if (mission == j.end() || !mission->is_object() || !mission->contains("items") || !(*mission)["items"].is_array()) {
    r.error = where("plan", "mission.items", "missing or not an array");
    return r;
  }
  r.error = unknown_key(*mission,
                        {"cruiseSpeed", "firmwareType", "hoverSpeed", "vehicleType", "version", "plannedHomePosition",
                         "items", "globalPlanAltitudeMode"},
                        "plan mission");
  if (r.error.empty()) r.error = check_version(*mission, "version", 2, "plan mission");
  if (!r.error.empty()) return r;
  bool have_takeoff = false;
  bool landed = false;
  r.mission.land = false;
  std::size_t index = 0;
  for (const json& it : (*mission)["items"]) {
    const std::string item = "item " + std::to_string(index) + " (waypoint " +
                             std::to_string(r.mission.waypoints.size()) + ")";
    ++index;
    if (!it.is_object()) {
      r.error = item + ": not an object";
      return r;
    }
    if (!it.contains("type") || it["type"] != "SimpleItem") {
      r.error = where(item, "type", "only SimpleItem is supported (no survey or complex items)");
      return r;
    }
    r.error = unknown_key(it,
                          {"type", "autoContinue", "doJumpId", "command", "frame", "params", "AMSLAltAboveTerrain",
                           "Altitude", "AltitudeMode"},
                          item);
    if (!r.error.empty()) return r;
    if (landed) {
      r.error = where(item, "command", "nothing may follow NAV_LAND (21)");
      return r;
    }
    if (!it.contains("command") || !it["command"].is_number_integer()) {
      r.error = where(item, "command", "missing or not an integer");
      return r;
    }
    const int command = it["command"].get<int>();
    if (!it.contains("params") || !it["params"].is_array() || it["params"].size() != 7) {
      r.error = where(item, "params", "must be an array of 7 values");
      return r;
    }
    double p[7];
    for (std::size_t k = 0; k < 7; ++k) {
      const json& v = it["params"][k];
      if (v.is_null()) {
        p[k] = 0;  // QGC writes null for unused parameters
      } else if (v.is_number() && std::isfinite(v.get<double>())) {
        p[k] = v.get<double>();
      } else if (v.is_number()) {
        r.error = where(item, "params[" + std::to_string(k) + "]", "must be finite");
        return r;
      } else {
        r.error = where(item, "params[" + std::to_string(k) + "]", "must be a number or null");
        return r;
      }
    }
    const bool navigation = command == 16 || command == 22 || command == 21;
    double x = p[4], y = p[5], z = p[6];
    if (navigation) {
      const int frame = it.contains("frame") && it["frame"].is_number_integer() ? it["frame"].get<int>() : -1;
      if (frame == 1) {  // LOCAL_NED -> z up
        y = -y;
        z = -z;
      } else if (frame != 4) {
        r.error = where(item, "frame", "must be 1 (MAV_FRAME_LOCAL_NED) or 4 (MAV_FRAME_LOCAL_ENU), got " +
                                           std::to_string(frame));
        return r;
      }
    }
    switch (command) {
      case 22:  // NAV_TAKEOFF
        if (have_takeoff || !r.mission.waypoints.empty()) {
          r.error = where(item, "command", "NAV_TAKEOFF (22) must come first, once");
          return r;
        }
        have_takeoff = true;
        r.mission.takeoff_height = z;
        break;
      case 16: {  // NAV_WAYPOINT
        Waypoint wp;
        wp.x = x;
        wp.y = y;
        wp.z = z;
        wp.hold_s = p[0];
        wp.yaw = p[3] * kDegToRad;
        r.mission.waypoints.push_back(wp);
        break;
      }
      case 21:  // NAV_LAND: at the last waypoint's x, y
        r.mission.land = true;
        landed = true;
        break;
      case 2000:  // IMAGE_START_CAPTURE
      case 203:   // DO_DIGICAM_CONTROL
        if (r.mission.waypoints.empty()) {
          r.error = where(item, "command", "a capture needs a waypoint before it");
          return r;
        }
        r.mission.waypoints.back().capture = true;
        break;
      case 178:  // DO_CHANGE_SPEED
        r.mission.speed = p[1];
        break;
      default:
        r.error = where(item, "command", "unsupported MAV_CMD " + std::to_string(command));
        return r;
    }
  }
  if (!have_takeoff) {
    r.error = where("plan", "mission.items", "no NAV_TAKEOFF (22) item");
    return r;
  }
  r.ok = true;
  return r;
}
}  // namespace

MissionParseResult parse_mission(std::string_view text) {
  MissionParseResult r;
  if (text.size() > kMaxMissionBytes) {
    r.error = "too large: " + std::to_string(text.size()) + " bytes (a mission file is at most " +
              std::to_string(kMaxMissionBytes) + ")";
    return r;
  }
  json j;
  try {
    j = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {  // parse_error, or out_of_range for a number too large
    // nlohmann's message names the line and column: "[json.exception.parse_error.101]
    // parse error at line 3, column 16: syntax error while parsing ..."
    std::string what = e.what();
    const auto id_end = what.find("] ");
    if (id_end != std::string::npos) what = what.substr(id_end + 2);
    r.error = "not valid JSON: " + what;
    return r;
  }
  if (!j.is_object()) {
    r.error = "top level must be a JSON object";
    return r;
  }
  if (j.contains("fileType")) {
    if (j["fileType"] != "Plan") {
      r.error = where("plan", "fileType", "must be \"Plan\"");
      return r;
    }
    return parse_plan(j);
  }
  if (j.contains("format") && j["format"] == "inspection-mav-mission") return parse_ours(j);
  r.error = "unknown format: neither a QGroundControl .plan (fileType) nor \"format\": \"inspection-mav-mission\"";
  return r;
}

MissionParseResult load_mission_file(const std::string& path) {
  MissionParseResult r;
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    r.error = "cannot open: no such file";
    return r;
  }
  if (!std::filesystem::is_regular_file(status)) {
    r.error = "not a regular file (a directory or a device is not a mission)";
    return r;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    r.error = "cannot open (permissions?)";
    return r;
  }
  // At most one byte past the cap is read, whatever the file's size claims.
  std::string text(kMaxMissionBytes + 1, '\0');
  in.read(text.data(), static_cast<std::streamsize>(text.size()));
  text.resize(static_cast<std::size_t>(in.gcount()));
  return parse_mission(text);
}

std::string validate_mission(const Mission& m, const MissionLimits& lim) {
  if (m.waypoints.empty()) return "mission: field 'waypoints': empty (nothing to fly)";
  if (m.waypoints.size() > lim.max_waypoints) {
    return "mission: field 'waypoints': more than " + std::to_string(lim.max_waypoints);
  }
  const double ceiling = lim.fence.max.z() - lim.fence.margin - lim.clearance;
  if (!(m.takeoff_height >= lim.min_height && m.takeoff_height <= ceiling)) {
    return "mission: field 'takeoff_height': " + std::to_string(m.takeoff_height) + " m is not within [" +
           std::to_string(lim.min_height) + ", " + std::to_string(ceiling) + "]";
  }
  if (!(m.speed > 0 && m.speed <= lim.max_speed)) {
    return "mission: field 'speed': " + std::to_string(m.speed) + " m/s is not within (0, " +
           std::to_string(lim.max_speed) + "]";
  }
  const Geofence& f = lim.fence;
  const double m_in = f.margin + lim.clearance;
  for (std::size_t i = 0; i < m.waypoints.size(); ++i) {
    const Waypoint& w = m.waypoints[i];
    const std::string item = "waypoint " + std::to_string(i);
    auto outside = [&](const char* field, double v, double lo, double hi) {
      return item + ": field '" + field + "': " + std::to_string(v) +
             " m is outside the hold minus its margin and clearance [" + std::to_string(lo) + ", " +
             std::to_string(hi) + "]";
    };
    if (!(w.x >= f.min.x() + m_in && w.x <= f.max.x() - m_in)) {
      return outside("x", w.x, f.min.x() + m_in, f.max.x() - m_in);
    }
    if (!(w.y >= f.min.y() + m_in && w.y <= f.max.y() - m_in)) {
      return outside("y", w.y, f.min.y() + m_in, f.max.y() - m_in);
    }
    if (!(w.z >= lim.min_height && w.z <= f.max.z() - m_in)) {
      return outside("z", w.z, lim.min_height, f.max.z() - m_in);
    }
    if (!std::isfinite(w.yaw)) return item + ": field 'yaw': must be finite";
    if (!(w.hold_s >= 0 && w.hold_s <= lim.max_hold_s)) {
      return item + ": field 'hold_s': " + std::to_string(w.hold_s) + " s is not within [0, " +
             std::to_string(lim.max_hold_s) + "]";
    }
  }
  return {};
}

}  // namespace control

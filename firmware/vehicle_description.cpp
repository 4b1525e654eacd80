#include "firmware/vehicle_description.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace firmware {

extern const char kBuiltinVehicleYaml[];  // generated from firmware/vehicles/pelican.yaml

namespace {

// Thrown inside the reader only; read/parse turn it into a ReadError.
struct Refused {
  int line;
  std::string reason;
};

std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

int line_of(const YAML::Node& n) { return n.Mark().line >= 0 ? n.Mark().line + 1 : 0; }

// Walks the document with the key path of every value, so that every error
// says where it is.
class Reader {
 public:
  // A mapping under `path` whose keys must be exactly `keys`.
  static void expect_map(const YAML::Node& n, const std::string& path, std::initializer_list<const char*> keys) {
    if (!n.IsMap()) throw Refused{line_of(n), (path.empty() ? std::string("the document") : path) + " must be a mapping"};
    const std::set<std::string> allowed(keys.begin(), keys.end());
    std::set<std::string> seen;
    for (auto it = n.begin(); it != n.end(); ++it) {
      const std::string k = it->first.Scalar();
      if (allowed.count(k) == 0) {
        std::string list;
        for (const char* a : keys) list += std::string(list.empty() ? "" : ", ") + a;
        throw Refused{line_of(it->first), join(path, k) + ": unknown key (expected one of " + list + ")"};
      }
      if (!seen.insert(k).second) throw Refused{line_of(it->first), join(path, k) + ": given twice"};
    }
    for (const char* k : keys) {
      if (seen.count(k) == 0) throw Refused{line_of(n), join(path, k) + ": missing"};
    }
  }
  static std::string join(const std::string& path, const std::string& key) {
    return path.empty() ? key : path + "." + key;
  }
  static double number(const YAML::Node& n, const std::string& path, double lo, double hi) {
    double v = 0.0;
    if (!n.IsScalar() || !YAML::convert<double>::decode(n, v) || !std::isfinite(v)) {
      throw Refused{line_of(n), path + ": '" + text(n) + "' is not a number"};
    }
    if (v < lo || v > hi) throw Refused{line_of(n), path + ": " + text(n) + " is outside " + shortest(lo) + ".." + shortest(hi)};
    return v;
  }
  static long long integer(const YAML::Node& n, const std::string& path, long long lo, long long hi) {
    long long v = 0;
    if (!n.IsScalar() || !YAML::convert<long long>::decode(n, v)) {
      throw Refused{line_of(n), path + ": '" + text(n) + "' is not an integer"};
    }
    if (v < lo || v > hi) {
      throw Refused{line_of(n), path + ": " + text(n) + " is outside " + std::to_string(lo) + ".." + std::to_string(hi)};
    }
    return v;
  }
  static double sign(const YAML::Node& n, const std::string& path) {
    const long long v = integer(n, path, -1, 1);
    if (v == 0) throw Refused{line_of(n), path + ": a sign is 1 or -1, not 0"};
    return static_cast<double>(v);
  }
  static std::string string(const YAML::Node& n, const std::string& path) {
    if (!n.IsScalar() || n.Scalar().empty()) throw Refused{line_of(n), path + ": must be a non-empty text"};
    return n.Scalar();
  }
  static std::vector<double> numbers(const YAML::Node& n, const std::string& path, std::size_t count, double lo,
                                     double hi) {
    if (!n.IsSequence() || n.size() != count) {
      throw Refused{line_of(n), path + ": must be a list of " + std::to_string(count) + " numbers"};
    }
    std::vector<double> out;
    for (std::size_t i = 0; i < count; ++i) out.push_back(number(n[i], path + "[" + std::to_string(i) + "]", lo, hi));
    return out;
  }
  static Eigen::Vector3d unit_vector(const YAML::Node& n, const std::string& path) {
    const auto v = numbers(n, path, 3, -1.0, 1.0);
    const Eigen::Vector3d d(v[0], v[1], v[2]);
    if (std::abs(d.norm() - 1.0) > 1e-6) throw Refused{line_of(n), path + ": must be a unit vector"};
    return d;
  }
  // {translation: [x, y, z], rotation: [[r00, r01, r02], [...], [...]]}, a proper rotation.
  static Eigen::Isometry3d mounting(const YAML::Node& n, const std::string& path) {
    expect_map(n, path, {"translation", "rotation"});
    const auto t = numbers(n["translation"], path + ".translation", 3, -2.0, 2.0);
    const YAML::Node r = n["rotation"];
    if (!r.IsSequence() || r.size() != 3) throw Refused{line_of(r), path + ".rotation: must be 3 rows of 3 numbers"};
    Eigen::Matrix3d R;
    for (std::size_t i = 0; i < 3; ++i) {
      const auto row = numbers(r[i], path + ".rotation[" + std::to_string(i) + "]", 3, -1.0, 1.0);
      for (std::size_t k = 0; k < 3; ++k) R(static_cast<int>(i), static_cast<int>(k)) = row[k];
    }
    if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0.0) {
      throw Refused{line_of(r), path + ".rotation: is not a rotation (orthonormal, determinant +1)"};
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = Eigen::Vector3d(t[0], t[1], t[2]);
    return T;
  }

 private:
  static std::string text(const YAML::Node& n) { return n.IsScalar() ? n.Scalar() : std::string("(not a value)"); }
};

using R = Reader;

ScannerDescription read_scanner(const YAML::Node& n) {
  const std::string p = "scanner";
  R::expect_map(n, p, {"port", "baud", "T_BS", "steps", "range", "rate_hz", "mirror_a", "mirror_b"});
  const drivers::urg::UrgModel device;  // what the driver checks the device against
  ScannerDescription s;
  s.port = R::string(n["port"], p + ".port");
  s.baud = static_cast<std::uint32_t>(R::integer(n["baud"], p + ".baud", 1200, 4'000'000));
  s.T_BS = R::mounting(n["T_BS"], p + ".T_BS");
  R::expect_map(n["steps"], p + ".steps", {"first", "last"});
  s.first_step = static_cast<int>(R::integer(n["steps"]["first"], p + ".steps.first", device.amin, device.amax));
  s.last_step = static_cast<int>(R::integer(n["steps"]["last"], p + ".steps.last", s.first_step, device.amax));
  R::expect_map(n["range"], p + ".range", {"min", "max"});
  const double dmin = device.dmin_mm * 1e-3, dmax = device.dmax_mm * 1e-3;
  s.min_range = R::number(n["range"]["min"], p + ".range.min", dmin, dmax);
  s.max_range = R::number(n["range"]["max"], p + ".range.max", s.min_range, dmax);
  s.rate_hz = R::number(n["rate_hz"], p + ".rate_hz", 0.1, 100.0);
  const char* names[2] = {"mirror_a", "mirror_b"};
  for (std::size_t k = 0; k < 2; ++k) {
    const std::string q = p + "." + names[k];
    const YAML::Node m = n[names[k]];
    R::expect_map(m, q, {"first", "last", "distance", "direction"});
    MirrorDescription& d = s.mirror[k];
    d.first = static_cast<int>(R::integer(m["first"], q + ".first", s.first_step, s.last_step));
    d.last = static_cast<int>(R::integer(m["last"], q + ".last", d.first, s.last_step));
    d.distance = R::number(m["distance"], q + ".distance", 0.0, 0.5);
    d.direction = R::unit_vector(m["direction"], q + ".direction");
  }
  const MirrorDescription &a = s.mirror[0], &b = s.mirror[1];
  if (a.last >= b.first) {
    throw Refused{line_of(n["mirror_b"]["first"]),
                  "scanner.mirror_b.first: " + std::to_string(b.first) + " is not after mirror_a (" +
                      std::to_string(a.first) + ".." + std::to_string(a.last) + "): the sectors are the two ends"};
  }
  if (b.first - a.last < 2) {
    throw Refused{line_of(n["mirror_b"]["first"]), "scanner.mirror_b.first: no step left between the mirrors"};
  }
  return s;
}

CameraDescription read_camera(const YAML::Node& n) {
  const std::string p = "camera";
  R::expect_map(n, p, {"device", "width", "height", "rate_hz", "intrinsics", "distortion", "T_BS"});
  CameraDescription c;
  c.device = R::string(n["device"], p + ".device");
  hal::replay::CameraCalibration& k = c.calibration;
  k.width = static_cast<int>(R::integer(n["width"], p + ".width", 16, 10000));
  k.height = static_cast<int>(R::integer(n["height"], p + ".height", 16, 10000));
  k.rate_hz = R::number(n["rate_hz"], p + ".rate_hz", 0.1, 500.0);
  const auto in = R::numbers(n["intrinsics"], p + ".intrinsics", 4, -1e5, 1e5);
  k.fu = in[0];
  k.fv = in[1];
  k.cu = in[2];
  k.cv = in[3];
  for (int i = 0; i < 2; ++i) {
    if (in[static_cast<std::size_t>(i)] <= 0.0) {
      throw Refused{line_of(n["intrinsics"]), p + ".intrinsics[" + std::to_string(i) + "]: a focal length must be positive"};
    }
  }
  const auto d = R::numbers(n["distortion"], p + ".distortion", 4, -10.0, 10.0);
  k.k1 = d[0];
  k.k2 = d[1];
  k.p1 = d[2];
  k.p2 = d[3];
  k.T_BS = R::mounting(n["T_BS"], p + ".T_BS");
  return c;
}

AutopilotDescription read_autopilot(const YAML::Node& n) {
  const std::string p = "autopilot";
  R::expect_map(n, p, {"port", "baud", "poll_rate_hz", "angle_units_per_rad", "yaw_rate_units_per_rad_s",
                       "thrust_units_at_full", "signs"});
  AutopilotDescription a;
  a.port = R::string(n["port"], p + ".port");
  a.baud = static_cast<std::uint32_t>(R::integer(n["baud"], p + ".baud", 1200, 4'000'000));
  a.poll_rate_hz = R::number(n["poll_rate_hz"], p + ".poll_rate_hz", 1.0, 1000.0);
  // At least 1 unit per rad (full stick = 2047 rad would be no limit at all).
  a.scale.angle_units_per_rad = R::number(n["angle_units_per_rad"], p + ".angle_units_per_rad", 1.0, 1e5);
  a.scale.yaw_rate_units_per_rad_s = R::number(n["yaw_rate_units_per_rad_s"], p + ".yaw_rate_units_per_rad_s", 1.0, 1e5);
  a.scale.thrust_units_at_full =
      R::number(n["thrust_units_at_full"], p + ".thrust_units_at_full", 1.0, drivers::asctec::kThrustMax);
  R::expect_map(n["signs"], p + ".signs", {"roll", "pitch", "yaw_rate"});
  a.scale.roll_sign = R::sign(n["signs"]["roll"], p + ".signs.roll");
  a.scale.pitch_sign = R::sign(n["signs"]["pitch"], p + ".signs.pitch");
  a.scale.yaw_rate_sign = R::sign(n["signs"]["yaw_rate"], p + ".signs.yaw_rate");
  return a;
}

BatteryDescription read_battery(const YAML::Node& n) {
  const std::string p = "battery";
  R::expect_map(n, p, {"cells", "full_v", "empty_v", "low_v", "critical_v", "capacity_ah"});
  BatteryDescription b;
  b.cells = static_cast<int>(R::integer(n["cells"], p + ".cells", 1, 12));
  // Per cell a LiPo lives between about 3.0 V and 4.35 V.
  const double lo = 3.0 * b.cells, hi = 4.35 * b.cells;
  b.full_v = R::number(n["full_v"], p + ".full_v", lo, hi);
  b.empty_v = R::number(n["empty_v"], p + ".empty_v", lo, b.full_v);
  b.low_v = R::number(n["low_v"], p + ".low_v", lo, b.full_v);
  b.critical_v = R::number(n["critical_v"], p + ".critical_v", lo, b.low_v);
  b.capacity_ah = R::number(n["capacity_ah"], p + ".capacity_ah", 0.1, 100.0);
  return b;
}

FlightDescription read_flight(const YAML::Node& n) {
  const std::string p = "flight";
  R::expect_map(n, p, {"armed_idle_timeout_s", "default_takeoff_height"});
  FlightDescription f;
  // Motors idling on the floor are always stopped in the end: no "never" here.
  f.armed_idle_timeout_s = R::number(n["armed_idle_timeout_s"], p + ".armed_idle_timeout_s", 1.0, 120.0);
  // At least the executive's lowest take-off height (it refuses lower ones).
  f.default_takeoff_height =
      R::number(n["default_takeoff_height"], p + ".default_takeoff_height", control::ExecutiveConfig{}.min_height, 20.0);
  return f;
}

hal::kit::Result<VehicleDescription> parse(const std::string& text, const std::string& name) {
  try {
    const YAML::Node root = YAML::Load(text);
    if (!root.IsDefined() || root.IsNull()) return hal::replay::ReadError{name, 0, "empty vehicle description"};
    if (root.IsMap() && root["reference"]) {
      R::expect_map(root, "", {"name", "scanner", "camera", "autopilot", "battery", "flight", "reference"});
    } else {
      R::expect_map(root, "", {"name", "scanner", "camera", "autopilot", "battery", "flight"});
    }
    VehicleDescription v;
    if (root["reference"]) {
      const YAML::Node n = root["reference"];
      const std::string p = "reference";
      R::expect_map(n, p, {"latitude_deg", "longitude_deg", "altitude_m"});
      control::GeoReference g;
      // Away from the poles, where a flat projection about the reference stays meaningful.
      g.latitude_deg = R::number(n["latitude_deg"], p + ".latitude_deg", -85.0, 85.0);
      g.longitude_deg = R::number(n["longitude_deg"], p + ".longitude_deg", -180.0, 180.0);
      g.altitude_m = R::number(n["altitude_m"], p + ".altitude_m", -500.0, 9000.0);
      v.reference = g;
    }
    v.source = name;
    v.name = R::string(root["name"], "name");
    v.scanner = read_scanner(root["scanner"]);
    v.camera = read_camera(root["camera"]);
    v.autopilot = read_autopilot(root["autopilot"]);
    v.battery = read_battery(root["battery"]);
    v.flight = read_flight(root["flight"]);
    return v;
  } catch (const Refused& r) {
    return hal::replay::ReadError{name, r.line, r.reason};
  } catch (const YAML::Exception& e) {
    return hal::replay::ReadError{name, e.mark.line >= 0 ? e.mark.line + 1 : 0, "not YAML: " + e.msg};
  }
}

}  // namespace

hal::kit::Result<VehicleDescription> parse_vehicle_description(const std::string& text, const std::string& name) {
  return parse(text, name);
}

hal::kit::Result<VehicleDescription> read_vehicle_description(const std::string& file) {
  std::ifstream in(file);
  if (!in) return hal::replay::ReadError{file, 0, "cannot open the vehicle description"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), file);
}

const VehicleDescription& builtin_vehicle() {
  static const VehicleDescription v = [] {
    auto r = parse(kBuiltinVehicleYaml, kBuiltinVehicleName);
    if (!r) {  // a build from a broken file; tests/firmware catches it before anything flies
      std::fprintf(stderr, "%s\n", r.error().message().c_str());
      std::abort();
    }
    return r.value();
  }();
  return v;
}

std::string vehicle_yaml(const VehicleDescription& v) {
  std::ostringstream o;
  auto vec = [](const auto& x, int n) {
    std::string s = "[";
    for (int i = 0; i < n; ++i) s += (i ? ", " : "") + shortest(x[i]);
    return s + "]";
  };
  auto mounting = [&](const Eigen::Isometry3d& T, const char* indent) {
    const Eigen::Matrix3d R = T.linear();
    o << indent << "translation: " << vec(T.translation(), 3) << "\n"
      << indent << "rotation: [" << vec(R.row(0), 3) << ", " << vec(R.row(1), 3) << ", " << vec(R.row(2), 3) << "]\n";
  };
  const ScannerDescription& s = v.scanner;
  o << "# vehicle description, from " << v.source << "\n"
    << "name: " << v.name << "\n"
    << "scanner:\n  port: " << s.port << "\n  baud: " << s.baud << "\n  T_BS:\n";
  mounting(s.T_BS, "    ");
  o << "  steps: {first: " << s.first_step << ", last: " << s.last_step << "}\n"
    << "  range: {min: " << shortest(s.min_range) << ", max: " << shortest(s.max_range) << "}\n"
    << "  rate_hz: " << shortest(s.rate_hz) << "\n";
  const char* names[2] = {"mirror_a", "mirror_b"};
  for (std::size_t k = 0; k < 2; ++k) {
    const MirrorDescription& m = s.mirror[k];
    o << "  " << names[k] << ": {first: " << m.first << ", last: " << m.last << ", distance: " << shortest(m.distance)
      << ", direction: " << vec(m.direction, 3) << "}\n";
  }
  const hal::replay::CameraCalibration& c = v.camera.calibration;
  o << "camera:\n  device: " << v.camera.device << "\n  width: " << c.width << "\n  height: " << c.height
    << "\n  rate_hz: " << shortest(c.rate_hz) << "\n  intrinsics: [" << shortest(c.fu) << ", " << shortest(c.fv)
    << ", " << shortest(c.cu) << ", " << shortest(c.cv) << "]\n  distortion: [" << shortest(c.k1) << ", "
    << shortest(c.k2) << ", " << shortest(c.p1) << ", " << shortest(c.p2) << "]\n  T_BS:\n";
  mounting(c.T_BS, "    ");
  const AutopilotDescription& a = v.autopilot;
  o << "autopilot:\n  port: " << a.port << "\n  baud: " << a.baud << "\n  poll_rate_hz: " << shortest(a.poll_rate_hz)
    << "\n  angle_units_per_rad: " << shortest(a.scale.angle_units_per_rad)
    << "\n  yaw_rate_units_per_rad_s: " << shortest(a.scale.yaw_rate_units_per_rad_s)
    << "\n  thrust_units_at_full: " << shortest(a.scale.thrust_units_at_full)
    << "\n  signs: {roll: " << shortest(a.scale.roll_sign) << ", pitch: " << shortest(a.scale.pitch_sign)
    << ", yaw_rate: " << shortest(a.scale.yaw_rate_sign) << "}\n";
  const BatteryDescription& b = v.battery;
  o << "battery:\n  cells: " << b.cells << "\n  full_v: " << shortest(b.full_v) << "\n  empty_v: " << shortest(b.empty_v)
    << "\n  low_v: " << shortest(b.low_v) << "\n  critical_v: " << shortest(b.critical_v)
    << "\n  capacity_ah: " << shortest(b.capacity_ah) << "\n";
  o << "flight:\n  armed_idle_timeout_s: " << shortest(v.flight.armed_idle_timeout_s)
    << "\n  default_takeoff_height: " << shortest(v.flight.default_takeoff_height) << "\n";
  if (v.reference) {
    o << "reference:\n  latitude_deg: " << shortest(v.reference->latitude_deg)
      << "\n  longitude_deg: " << shortest(v.reference->longitude_deg)
      << "\n  altitude_m: " << shortest(v.reference->altitude_m) << "\n";
  }
  return o.str();
}

drivers::urg::UrgDriverConfig urg_config(const VehicleDescription& v) {
  drivers::urg::UrgDriverConfig c;
  const ScannerDescription& s = v.scanner;
  c.path = s.port;
  c.baud = s.baud;
  c.first_step = static_cast<std::uint16_t>(s.first_step);
  c.last_step = static_cast<std::uint16_t>(s.last_step);
  c.mirror_a = {static_cast<std::uint16_t>(s.mirror[0].first), static_cast<std::uint16_t>(s.mirror[0].last)};
  c.mirror_b = {static_cast<std::uint16_t>(s.mirror[1].first), static_cast<std::uint16_t>(s.mirror[1].last)};
  return c;
}

hal::replay::LaserCalibration laser_calibration(const VehicleDescription& v, int first_step, int last_step) {
  const ScannerDescription& s = v.scanner;
  const drivers::urg::UrgModel device;
  hal::replay::LaserCalibration c;
  c.present = true;
  c.T_BL = s.T_BS;
  c.rate_hz = s.rate_hz;
  c.beams = last_step - first_step + 1;
  c.angle_increment = 2.0 * std::numbers::pi / device.ares;
  const double step0 = -device.afrt * c.angle_increment;  // the angle of device step 0
  c.angle_min = step0 + c.angle_increment * first_step;
  c.min_range = s.min_range;
  c.max_range = s.max_range;
  c.mirror_count = 2;
  for (std::size_t k = 0; k < 2; ++k) {
    const MirrorDescription& m = s.mirror[k];
    hal::replay::MirrorBeams& b = c.mirror[k];
    b.first_beam = m.first - first_step;
    b.last_beam = m.last - first_step;
    const double a = step0 + c.angle_increment * 0.5 * (m.first + m.last);  // the sector's centre beam
    b.origin_B = s.T_BS * Eigen::Vector3d(m.distance * std::cos(a), m.distance * std::sin(a), 0.0);
    b.direction_B = m.direction;
    b.range_offset = m.distance;
  }
  return c;
}

void apply_vehicle(const VehicleDescription& v, control::ExecutiveConfig& c) {
  c.armed_idle_timeout_s = v.flight.armed_idle_timeout_s;
  c.default_takeoff_height = v.flight.default_takeoff_height;
  c.failsafe.battery_low_v = v.battery.low_v;
  c.failsafe.battery_critical_v = v.battery.critical_v;
}

drivers::asctec::AsctecLinkConfig asctec_config(const VehicleDescription& v) {
  drivers::asctec::AsctecLinkConfig c;
  c.path = v.autopilot.port;
  c.baud = v.autopilot.baud;
  c.poll_rate_hz = v.autopilot.poll_rate_hz;
  c.scale = v.autopilot.scale;
  return c;
}

hal::replay::CameraCalibration replay_camera(const hal::replay::CameraCalibration& dataset, const VehicleDescription& v) {
  return hal::kit::is_valid(dataset) ? dataset : v.camera.calibration;
}

estimation::fusion::FusionConfig flight_fusion_config(const VehicleDescription& v, bool camera) {
  estimation::fusion::FusionConfig c;
  apply_laser_calibration(laser_calibration(v, v.scanner.first_step, v.scanner.last_step), c);
  // The tracker's fixes come over the base-station link: the topology
  // switches them on where one exists (TopologyOptions::tracker).
  c.enabled[static_cast<std::size_t>(estimation::fusion::Source::ground_camera)] = camera;
  c.enabled[static_cast<std::size_t>(estimation::fusion::Source::tracker)] = false;
  c.enabled[static_cast<std::size_t>(estimation::fusion::Source::rangefinder)] = false;
  return c;
}

void horizontal_beams(const hal::replay::LaserCalibration& l, int& first, int& last) {
  first = 0;
  last = l.beams - 1;
  for (int k = 0; k < l.mirror_count && k < 2; ++k) {
    const auto& m = l.mirror[k];
    if (m.last_beam < l.beams / 2) {
      first = std::max(first, m.last_beam + 1);
    } else {
      last = std::min(last, m.first_beam - 1);
    }
  }
}

void apply_laser_calibration(const hal::replay::LaserCalibration& l, estimation::fusion::FusionConfig& c) {
  c.laser_odometer.geometry.T_BL = l.T_BL;
  c.laser_odometer.geometry.min_range = std::max(l.min_range, c.laser_odometer.geometry.min_range);
  c.laser_odometer.geometry.max_range = l.max_range;
  // Match on the beams between the mirror sectors (they look at the floor).
  horizontal_beams(l, c.laser_odometer.first_beam, c.laser_odometer.last_beam);
  c.mirror_heights = l.mirror_count > 0;
  for (int k = 0; k < 2; ++k) {
    const auto& m = l.mirror[k];
    c.mirror.sector[k] = {m.first_beam, m.last_beam, m.origin_B, m.direction_B, m.range_offset};
  }
  if (l.mirror_count == 1) c.mirror.sector[1] = c.mirror.sector[0];
  c.mirror.min_range = l.min_range;
  c.mirror.max_range = l.max_range;
}

std::vector<LinkParameter> vehicle_parameters(const VehicleDescription& v) {
  const ScannerDescription& s = v.scanner;
  const hal::replay::CameraCalibration& c = v.camera.calibration;
  const BatteryDescription& b = v.battery;
  return {
      link_parameter("BAT_CELLS", b.cells),
      link_parameter("BAT_FULL_V", b.full_v),
      link_parameter("BAT_EMPTY_V", b.empty_v),
      link_parameter("BAT_LOW_V", b.low_v),
      link_parameter("BAT_CRIT_V", b.critical_v),
      link_parameter("BAT_CAPACITY_AH", b.capacity_ah),
      link_parameter("LAS_RATE_HZ", s.rate_hz),
      link_parameter("LAS_MIN_RANGE", s.min_range),
      link_parameter("LAS_MAX_RANGE", s.max_range),
      link_parameter("LAS_FIRST_STEP", s.first_step),
      link_parameter("LAS_LAST_STEP", s.last_step),
      link_parameter("LAS_MIR_A_FIRST", s.mirror[0].first),
      link_parameter("LAS_MIR_A_LAST", s.mirror[0].last),
      link_parameter("LAS_MIR_B_FIRST", s.mirror[1].first),
      link_parameter("LAS_MIR_B_LAST", s.mirror[1].last),
      link_parameter("CAM_RATE_HZ", c.rate_hz),
      link_parameter("CAM_WIDTH", c.width),
      link_parameter("CAM_HEIGHT", c.height),
      link_parameter("CAM_FU", c.fu),
      link_parameter("CAM_FV", c.fv),
      link_parameter("CAM_CU", c.cu),
      link_parameter("CAM_CV", c.cv),
      link_parameter("LL_POLL_HZ", v.autopilot.poll_rate_hz),
      link_parameter("FLT_IDLE_DISARM", v.flight.armed_idle_timeout_s),
      link_parameter("FLT_TAKEOFF_ALT", v.flight.default_takeoff_height),
  };
}

}  // namespace firmware

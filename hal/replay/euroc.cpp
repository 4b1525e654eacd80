#include "hal/replay/euroc.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "hal/replay/angle_repair.hpp"
#include "hal/replay/stream_reader.hpp"

namespace fs = std::filesystem;

namespace hal::replay {
namespace {

// An accelerometer stream that contradicts itself as a multicopter's
// specific force (EuRoC's imu0: about +9.8 m/s^2 along body z in hover or at
// rest): empty, or why not. The medians over the whole stream, so that
// manoeuvres do not matter; a wrong sign or unit does not come and go.
std::string accelerometer_convention_problem(const std::vector<ImuSample>& imu) {
  if (imu.size() < 10) return {};
  std::vector<double> z, norm;
  z.reserve(imu.size());
  norm.reserve(imu.size());
  for (const ImuSample& s : imu) {
    z.push_back(s.accel.z());
    norm.push_back(s.accel.norm());
  }
  const auto median = [](std::vector<double>& v) {
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    return v[v.size() / 2];
  };
  const double mz = median(z), mn = median(norm);
  char b[320];
  if (mn > 0.5 && mn < 2.0) {
    std::snprintf(b, sizeof b,
                  "the accelerometer's magnitude is %.2f (median of %zu samples): it looks like g, not m/s^2 "
                  "(imu0 holds specific force in m/s^2, about 9.8 at rest)",
                  mn, imu.size());
    return b;
  }
  if (mz < -0.5 * 9.80665) {
    std::snprintf(b, sizeof b,
                  "the accelerometer reads %.2f m/s^2 on body z (median of %zu samples): imu0 holds specific force, "
                  "about +9.8 at rest or in hover; this is gravity's sign (the sFly convention): negate it",
                  mz, imu.size());
    return b;
  }
  return {};
}


// sensor.yaml read with yaml-cpp, then seen flat: "key" for a top-level
// value, "parent.key" for one level of nesting (T_BS.data), each with the line
// of its value; a list as its text "[a, b, ...]". OpenCV's "%YAML:1.0" first
// line (EuRoC writes it; it is not YAML) is read as a comment.
struct YamlValue {
  std::string text;
  int line = 0;
};

std::string flat_text(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) {
    std::string t = "[";
    for (std::size_t i = 0; i < n.size(); ++i) t += (i ? ", " : "") + flat_text(n[i]);
    return t + "]";
  }
  if (n.IsNull()) return "";
  return "{...}";
}

// The line of the '[' or '{' that is never closed (comments skipped), or 0.
int unclosed_bracket_line(const std::string& text) {
  std::vector<int> open;
  int line = 1;
  bool comment = false;
  for (const char ch : text) {
    if (ch == '\n') {
      ++line;
      comment = false;
      continue;
    }
    if (comment) continue;
    if (ch == '#') comment = true;
    if (ch == '[' || ch == '{') open.push_back(line);
    if ((ch == ']' || ch == '}') && !open.empty()) open.pop_back();
  }
  return open.empty() ? 0 : open.front();
}

kit::Result<std::map<std::string, YamlValue>> parse_flat_yaml(const std::string& file) {
  std::ifstream in(file);
  if (!in) return ReadError{file, 0, "cannot open file"};
  std::ostringstream buf;
  buf << in.rdbuf();
  std::string text = buf.str();
  if (text.rfind("%YAML:", 0) == 0) text[0] = '#';
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    if (e.msg.find("flow not found") != std::string::npos) {
      return ReadError{file, unclosed_bracket_line(text), "unterminated list '[' (" + e.msg + ")"};
    }
    return ReadError{file, e.mark.line + 1, "not YAML: " + e.msg};
  }
  std::map<std::string, YamlValue> out;
  if (root.IsNull()) return out;
  if (!root.IsMap()) return ReadError{file, root.Mark().line + 1, "expected 'key: value' lines"};
  for (auto it = root.begin(); it != root.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (key.empty()) return ReadError{file, it->first.Mark().line + 1, "empty key"};
    if (it->second.IsMap()) {
      for (auto jt = it->second.begin(); jt != it->second.end(); ++jt) {
        out[key + "." + jt->first.Scalar()] = {flat_text(jt->second), jt->second.Mark().line + 1};
      }
    } else {
      out[key] = {flat_text(it->second), it->second.Mark().line + 1};
    }
  }
  return out;
}

kit::Result<std::vector<double>> yaml_list(const std::string& file, const std::map<std::string, YamlValue>& y,
                                      const std::string& key, std::size_t count) {
  const auto it = y.find(key);
  if (it == y.end()) return ReadError{file, 0, "missing key '" + key + "'"};
  std::string body = it->second.text;
  if (body.size() < 2 || body.front() != '[' || body.back() != ']') {
    return ReadError{file, it->second.line, "'" + key + "' must be a list [..]"};
  }
  body = body.substr(1, body.size() - 2);
  std::vector<double> out;
  for (const auto f : split_fields(body)) {
    auto v = parse_double(f);
    if (!v) return ReadError{file, it->second.line, "'" + key + "' holds a non-number '" + std::string(f) + "'"};
    out.push_back(*v);
  }
  if (out.size() != count) {
    return ReadError{file, it->second.line,
                     "'" + key + "' needs " + std::to_string(count) + " numbers, has " + std::to_string(out.size())};
  }
  return out;
}

std::string mav0_of(const std::string& path) {
  if (fs::is_directory(fs::path(path) / "mav0")) return (fs::path(path) / "mav0").string();
  return path;
}

// A 4x4 row-major rigid transform under `key` (T_BS.data, T_BL.data).
kit::Result<Eigen::Isometry3d> yaml_rigid(const std::string& file, const std::map<std::string, YamlValue>& y,
                                     const std::string& key, const std::string& name) {
  auto list = yaml_list(file, y, key, 16);
  if (!list) return list.error();
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) m(r, k) = list.value()[static_cast<std::size_t>(r * 4 + k)];
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0.0 ||
      m.row(3).head<3>().norm() > 1e-9 || std::abs(m(3, 3) - 1.0) > 1e-9) {
    return ReadError{file, y.at(key).line, name + " is not a rigid transform"};
  }
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = m.topRightCorner<3, 1>();
  return T;
}

kit::Result<double> yaml_number(const std::string& file, const std::map<std::string, YamlValue>& y,
                           const std::string& key) {
  const auto it = y.find(key);
  if (it == y.end()) return ReadError{file, 0, "missing key '" + key + "'"};
  const auto v = parse_double(it->second.text);
  if (!v) return ReadError{file, it->second.line, "'" + key + "' must be a number, is '" + it->second.text + "'"};
  return *v;
}

// A number that must be an integer in [lo, hi].
kit::Result<int> yaml_int(const std::string& file, const std::map<std::string, YamlValue>& y, const std::string& key,
                     int lo, int hi) {
  const auto it = y.find(key);
  if (it == y.end()) return ReadError{file, 0, "missing key '" + key + "'"};
  const auto v = parse_int(it->second.text);
  if (!v || *v < lo || *v > hi) {
    return ReadError{file, it->second.line,
                     "'" + key + "' must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                         "], is '" + it->second.text + "'"};
  }
  return static_cast<int>(*v);
}

// Shortest text that reads back to the same double.
std::string shortest(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

void write_matrix(std::ostream& o, const Eigen::Matrix4d& m) {
  o << "  cols: 4\n  rows: 4\n  data: [";
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < 4; ++k) o << m(r, k) << (r == 3 && k == 3 ? "" : ", ");
    if (r < 3) o << "\n         ";
  }
  o << "]\n";
}

// The URG's raw range field: 18 bits of mm.
constexpr std::int64_t kMaxRangeMm = 262'143;

kit::Result<bool> read_scans(const std::string& file, Dataset& d) {
  auto lines = read_lines(file);
  if (!lines) return lines.error();
  const std::size_t beams = static_cast<std::size_t>(d.laser.beams);
  TimeNs last = -1;
  for (const TextLine& l : lines.value()) {
    if (is_comment_or_blank(l.text, "#")) continue;
    const auto f = split_fields(l.text);
    if (f.size() != beams + 1) {
      return ReadError{file, l.number,
                       "expected the timestamp and " + std::to_string(beams) + " ranges (sensor.yaml beams), found " +
                           std::to_string(f.size()) + " fields"};
    }
    const auto t = parse_timestamp_ns(f[0]);
    if (!t) return ReadError{file, l.number, "bad timestamp '" + std::string(f[0]) + "'"};
    if (*t <= last) return ReadError{file, l.number, "timestamp does not increase"};
    last = *t;
    ScanRecord s;
    s.t = *t;
    s.ranges.resize(beams);
    for (std::size_t k = 0; k < beams; ++k) {
      const auto mm = parse_int(f[k + 1]);
      if (!mm || *mm < 0 || *mm > kMaxRangeMm) {
        return ReadError{file, l.number,
                         "field " + std::to_string(k + 2) + " is not a range in integer mm (0.." +
                             std::to_string(kMaxRangeMm) + "): '" + std::string(f[k + 1]) + "'"};
      }
      // The float nearest to mm / 1000 (a float product would be off by an ulp).
      s.ranges[k] = *mm == 0 ? std::numeric_limits<float>::quiet_NaN()
                             : static_cast<float>(static_cast<double>(*mm) / 1000.0);
    }
    d.scans.push_back(std::move(s));
  }
  if (d.scans.empty()) return ReadError{file, 0, "no data lines"};
  return true;
}

kit::Result<bool> read_tracker(const std::string& file, Dataset& d) {
  auto lines = read_lines(file);
  if (!lines) return lines.error();
  TimeNs last = -1;
  for (const TextLine& l : lines.value()) {
    if (is_comment_or_blank(l.text, "#")) continue;
    const auto f = split_fields(l.text);
    if (f.size() != 6) {
      return ReadError{file, l.number,
                       "expected 6 fields (timestamp, arrival, p_x, p_y, p_z, sigma), found " + std::to_string(f.size())};
    }
    const auto t = parse_timestamp_ns(f[0]);
    if (!t) return ReadError{file, l.number, "bad timestamp '" + std::string(f[0]) + "'"};
    if (*t <= last) return ReadError{file, l.number, "timestamp does not increase"};
    last = *t;
    const auto arrival = parse_timestamp_ns(f[1]);
    if (!arrival) return ReadError{file, l.number, "bad arrival time '" + std::string(f[1]) + "'"};
    if (*arrival < *t) return ReadError{file, l.number, "arrival is before the measurement time"};
    auto v = parse_numeric_row(file, l, 2, 6);
    if (!v) return v.error();
    const auto& x = v.value();
    if (x[3] <= 0.0) return ReadError{file, l.number, "sigma must be positive"};
    d.tracker.push_back({*t, *arrival, {x[0], x[1], x[2]}, x[3]});
  }
  if (d.tracker.empty()) return ReadError{file, 0, "no data lines"};
  return true;
}

}  // namespace

kit::Result<LaserCalibration> read_laser_yaml(const std::string& file) {
  auto parsed = parse_flat_yaml(file);
  if (!parsed) return parsed.error();
  const auto& y = parsed.value();
  LaserCalibration c;
  c.present = true;
  auto T = yaml_rigid(file, y, "T_BL.data", "T_BL");
  if (!T) return T.error();
  c.T_BL = T.value();
  auto rate = yaml_number(file, y, "rate_hz");
  if (!rate) return rate.error();
  if (rate.value() <= 0.0) return ReadError{file, y.at("rate_hz").line, "rate_hz must be positive"};
  c.rate_hz = rate.value();
  auto beams = yaml_int(file, y, "beams", 1, 100'000);
  if (!beams) return beams.error();
  c.beams = beams.value();
  auto amin = yaml_number(file, y, "angle_min");
  if (!amin) return amin.error();
  c.angle_min = amin.value();
  auto ainc = yaml_number(file, y, "angle_increment");
  if (!ainc) return ainc.error();
  if (ainc.value() == 0.0) return ReadError{file, y.at("angle_increment").line, "angle_increment must not be 0"};
  c.angle_increment = ainc.value();
  auto rmin = yaml_number(file, y, "min_range");
  if (!rmin) return rmin.error();
  auto rmax = yaml_number(file, y, "max_range");
  if (!rmax) return rmax.error();
  if (rmin.value() < 0.0 || rmax.value() <= rmin.value()) {
    return ReadError{file, y.at("max_range").line, "need 0 <= min_range < max_range"};
  }
  c.min_range = rmin.value();
  c.max_range = rmax.value();
  auto mc = yaml_int(file, y, "mirror_count", 0, 2);
  if (!mc) return mc.error();
  c.mirror_count = mc.value();
  for (int k = 0; k < c.mirror_count; ++k) {
    const std::string m = "mirror" + std::to_string(k);
    MirrorBeams& b = c.mirror[k];
    auto range = yaml_list(file, y, m + ".beams", 2);
    if (!range) return range.error();
    const double first = range.value()[0], last = range.value()[1];
    if (first != std::floor(first) || last != std::floor(last) || first < 0 || last < first || last >= c.beams) {
      return ReadError{file, y.at(m + ".beams").line,
                       m + ".beams must be [first, last], integers with 0 <= first <= last < beams"};
    }
    b.first_beam = static_cast<int>(first);
    b.last_beam = static_cast<int>(last);
    auto o = yaml_list(file, y, m + ".origin_B", 3);
    if (!o) return o.error();
    b.origin_B = Eigen::Vector3d(o.value()[0], o.value()[1], o.value()[2]);
    auto dir = yaml_list(file, y, m + ".direction_B", 3);
    if (!dir) return dir.error();
    const Eigen::Vector3d dv(dir.value()[0], dir.value()[1], dir.value()[2]);
    if (std::abs(dv.norm() - 1.0) > 1e-6) return ReadError{file, y.at(m + ".direction_B").line, m + ".direction_B must be a unit vector"};
    b.direction_B = dv.normalized();
    auto off = yaml_number(file, y, m + ".range_offset");
    if (!off) return off.error();
    if (off.value() < 0.0) return ReadError{file, y.at(m + ".range_offset").line, m + ".range_offset must not be negative"};
    b.range_offset = off.value();
  }
  if (c.mirror_count == 2 && c.mirror[0].last_beam >= c.mirror[1].first_beam && c.mirror[1].last_beam >= c.mirror[0].first_beam) {
    return ReadError{file, y.at("mirror1.beams").line, "mirror0 and mirror1 share beams"};
  }
  return c;
}

std::string laser_yaml(const LaserCalibration& c) {
  std::ostringstream o;
  o << "# Laser scanner (inspection-mav). Frames and units: docs/datasets.md\n"
    << "sensor_type: laser\ncomment: scanning range finder, ranges in scan0/data.csv in mm, 0 for no return\n"
    << "T_BL:\n  cols: 4\n  rows: 4\n  data: [";
  const Eigen::Matrix4d m = c.T_BL.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < 4; ++k) o << shortest(m(r, k)) << (r == 3 && k == 3 ? "" : k == 3 ? "," : ", ");
    if (r < 3) o << "\n         ";
  }
  auto vec = [](const Eigen::Vector3d& v) {
    return "[" + shortest(v.x()) + ", " + shortest(v.y()) + ", " + shortest(v.z()) + "]";
  };
  o << "]\n"
    << "rate_hz: " << shortest(c.rate_hz) << "\n"
    << "beams: " << c.beams << "\n"
    << "angle_min: " << shortest(c.angle_min) << "\n"
    << "angle_increment: " << shortest(c.angle_increment) << "\n"
    << "min_range: " << shortest(c.min_range) << "\n"
    << "max_range: " << shortest(c.max_range) << "\n"
    << "mirror_count: " << c.mirror_count << "\n";
  for (int k = 0; k < c.mirror_count && k < 2; ++k) {
    const MirrorBeams& b = c.mirror[k];
    o << "mirror" << k << ":\n"
      << "  beams: [" << b.first_beam << ", " << b.last_beam << "]\n"
      << "  origin_B: " << vec(b.origin_B) << "\n"
      << "  direction_B: " << vec(b.direction_B) << "\n"
      << "  range_offset: " << shortest(b.range_offset) << "\n";
  }
  return o.str();
}

kit::Result<CameraCalibration> read_camera_yaml(const std::string& file) {
  auto parsed = parse_flat_yaml(file);
  if (!parsed) return parsed.error();
  const auto& y = parsed.value();
  CameraCalibration c;
  auto tbs = yaml_rigid(file, y, "T_BS.data", "T_BS");
  if (!tbs) return tbs.error();
  c.T_BS = tbs.value();

  const auto rate = y.find("rate_hz");
  if (rate == y.end()) return ReadError{file, 0, "missing key 'rate_hz'"};
  const auto hz = parse_double(rate->second.text);
  if (!hz || *hz <= 0.0) return ReadError{file, rate->second.line, "rate_hz must be a positive number"};
  c.rate_hz = *hz;

  auto res = yaml_list(file, y, "resolution", 2);
  if (!res) return res.error();
  c.width = static_cast<int>(res.value()[0]);
  c.height = static_cast<int>(res.value()[1]);
  if (c.width <= 0 || c.height <= 0 || c.width > 10000 || c.height > 10000) {
    return ReadError{file, y.at("resolution").line, "resolution out of range"};
  }
  const auto model = y.find("camera_model");
  if (model != y.end() && model->second.text != "pinhole") {
    return ReadError{file, model->second.line, "camera_model '" + model->second.text + "' is not supported (pinhole)"};
  }
  auto in = yaml_list(file, y, "intrinsics", 4);
  if (!in) return in.error();
  c.fu = in.value()[0];
  c.fv = in.value()[1];
  c.cu = in.value()[2];
  c.cv = in.value()[3];
  if (c.fu <= 0.0 || c.fv <= 0.0) return ReadError{file, y.at("intrinsics").line, "focal lengths must be positive"};
  const auto dm = y.find("distortion_model");
  if (dm != y.end() && dm->second.text != "radial-tangential" && dm->second.text != "radtan") {
    return ReadError{file, dm->second.line,
                     "distortion_model '" + dm->second.text + "' is not supported (radial-tangential)"};
  }
  if (y.count("distortion_coefficients") != 0) {
    auto d = yaml_list(file, y, "distortion_coefficients", 4);
    if (!d) return d.error();
    c.k1 = d.value()[0];
    c.k2 = d.value()[1];
    c.p1 = d.value()[2];
    c.p2 = d.value()[3];
  }
  return c;
}

kit::Result<Dataset> read_euroc(const std::string& path, const ReadOptions& options) {
  Dataset d;
  d.format = DatasetFormat::euroc;
  d.root = mav0_of(path);
  const fs::path mav0(d.root);
  if (!fs::is_directory(mav0 / "cam0")) return ReadError{(mav0 / "cam0").string(), 0, "missing folder"};

  auto cam = read_camera_yaml((mav0 / "cam0" / "sensor.yaml").string());
  if (!cam) return cam.error();
  d.camera = cam.value();

  // cam0/data.csv: timestamp, filename (under cam0/data/).
  {
    const std::string file = (mav0 / "cam0" / "data.csv").string();
    auto lines = read_lines(file);
    if (!lines) return lines.error();
    TimeNs last = -1;
    for (const TextLine& l : lines.value()) {
      if (is_comment_or_blank(l.text, "#")) continue;
      const auto f = split_fields(l.text);
      if (f.size() < 2 || f[1].empty()) return ReadError{file, l.number, "expected 'timestamp,filename'"};
      const auto t = parse_timestamp_ns(f[0]);
      if (!t) return ReadError{file, l.number, "bad timestamp '" + std::string(f[0]) + "'"};
      if (*t <= last) return ReadError{file, l.number, "timestamp does not increase"};
      last = *t;
      const fs::path image = mav0 / "cam0" / "data" / std::string(f[1]);
      if (!fs::is_regular_file(image)) return ReadError{file, l.number, "image file missing: " + image.string()};
      d.frames.push_back({*t, image.string()});
    }
    if (d.frames.empty()) return ReadError{file, 0, "no frames"};
  }

  auto att = read_table((mav0 / "attitude0" / "data.csv").string(), {"#", TimestampUnit::nanoseconds, 3},
                        [&](TimeNs t, const std::vector<double>& v) {
                          d.attitude.push_back({t, v[0], v[1], v[2]});
                          return std::string{};
                        });
  if (!att) return att.error();

  auto hgt = read_table((mav0 / "height0" / "data.csv").string(), {"#", TimestampUnit::nanoseconds, 1},
                        [&](TimeNs t, const std::vector<double>& v) {
                          if (v[0] < 0.0) return std::string("negative height");
                          d.height.push_back({t, v[0]});
                          return std::string{};
                        });
  if (!hgt) return hgt.error();

  if (fs::exists(mav0 / "imu0" / "data.csv")) {
    auto imu = read_table((mav0 / "imu0" / "data.csv").string(), {"#", TimestampUnit::nanoseconds, 6},
                          [&](TimeNs t, const std::vector<double>& v) {
                            d.imu.push_back({t, {v[0], v[1], v[2]}, {v[3], v[4], v[5]}});
                            return std::string{};
                          });
    if (!imu) return imu.error();
    if (std::string why = accelerometer_convention_problem(d.imu); !why.empty()) {
      return ReadError{(mav0 / "imu0" / "data.csv").string(), 0, why};
    }
  }
  if (fs::exists(mav0 / "state_groundtruth_estimate0" / "data.csv")) {
    auto gt = read_table((mav0 / "state_groundtruth_estimate0" / "data.csv").string(),
                         {"#", TimestampUnit::nanoseconds, 7}, [&](TimeNs t, const std::vector<double>& v) {
                           const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
                           if (std::abs(q.norm() - 1.0) > 1e-3) return std::string("quaternion is not unit length");
                           d.groundtruth.push_back({t, {v[0], v[1], v[2]}, q.normalized()});
                           return std::string{};
                         });
    if (!gt) return gt.error();
  }

  // scan0: sensor.yaml first (the range count of every line comes from it).
  if (fs::exists(mav0 / "scan0")) {
    auto laser = read_laser_yaml((mav0 / "scan0" / "sensor.yaml").string());
    if (!laser) return laser.error();
    d.laser = laser.value();
    auto scans = read_scans((mav0 / "scan0" / "data.csv").string(), d);
    if (!scans) return scans.error();
  }
  if (fs::exists(mav0 / "tracker0")) {
    auto tracker = read_tracker((mav0 / "tracker0" / "data.csv").string(), d);
    if (!tracker) return tracker.error();
  }
  if (fs::exists(mav0 / "baro0")) {
    auto baro = read_table((mav0 / "baro0" / "data.csv").string(), {"#", TimestampUnit::nanoseconds, 1},
                           [&](TimeNs t, const std::vector<double>& v) {
                             if (v.size() != 1) return "expected 2 fields (timestamp, height), found " + std::to_string(v.size() + 1);
                             d.baro.push_back({t, v[0]});
                             return std::string{};
                           });
    if (!baro) return baro.error();
  }

  // Onboard yaw may wrap; a sample no motion can produce is bridged over.
  std::vector<TimeNs> ts;
  std::vector<double> yaw;
  for (const auto& a : d.attitude) {
    ts.push_back(a.t);
    yaw.push_back(a.yaw);
  }
  const auto rep = repair_angle_series(ts, yaw, nullptr, AngleRepairOptions{});
  if (rep.flagged > 0) {
    if (options.repair_angles) {
      for (std::size_t k = 0; k < yaw.size(); ++k) d.attitude[k].yaw = yaw[k];
    }
    d.repairs.push_back(repair_text("attitude0 yaw", rep, options.repair_angles));
  }
  return d;
}

std::string camera_yaml(const CameraCalibration& c) {
  std::ostringstream o;
  o.precision(17);
  o << "# Ground camera (inspection-mav). Frames and units: docs/datasets.md\n"
    << "sensor_type: camera\ncomment: downward camera\n"
    << "T_BS:\n";
  write_matrix(o, c.T_BS.matrix());
  o << "rate_hz: " << c.rate_hz << "\n"
    << "resolution: [" << c.width << ", " << c.height << "]\n"
    << "camera_model: pinhole\n"
    << "intrinsics: [" << c.fu << ", " << c.fv << ", " << c.cu << ", " << c.cv << "]\n"
    << "distortion_model: radial-tangential\n"
    << "distortion_coefficients: [" << c.k1 << ", " << c.k2 << ", " << c.p1 << ", " << c.p2 << "]\n";
  return o.str();
}

kit::Result<bool> write_euroc(const std::string& path, const Dataset& d,
                         const std::function<bool(std::size_t, const std::string&)>& write_image) {
  const fs::path mav0 = fs::path(path) / "mav0";
  std::error_code ec;
  for (const char* sub : {"cam0/data", "attitude0", "height0"}) {
    fs::create_directories(mav0 / sub, ec);
    if (ec) return ReadError{(mav0 / sub).string(), 0, "cannot create folder: " + ec.message()};
  }
  auto open = [](const fs::path& p, std::ofstream& o) {
    o.open(p);
    o.precision(10);
    return static_cast<bool>(o);
  };
  std::ofstream o;
  if (!open(mav0 / "cam0" / "sensor.yaml", o)) return ReadError{(mav0 / "cam0/sensor.yaml").string(), 0, "cannot write"};
  o << camera_yaml(d.camera);
  o.close();

  if (!open(mav0 / "cam0" / "data.csv", o)) return ReadError{(mav0 / "cam0/data.csv").string(), 0, "cannot write"};
  o << "#timestamp [ns],filename\n";
  for (std::size_t i = 0; i < d.frames.size(); ++i) {
    const std::string name = std::to_string(d.frames[i].t) + ".png";
    const fs::path image = mav0 / "cam0" / "data" / name;
    if (!write_image(i, image.string())) return ReadError{image.string(), 0, "cannot write image"};
    o << d.frames[i].t << "," << name << "\n";
  }
  o.close();

  if (!open(mav0 / "attitude0" / "data.csv", o)) return ReadError{(mav0 / "attitude0/data.csv").string(), 0, "cannot write"};
  o << "#timestamp [ns],roll [rad],pitch [rad],yaw [rad]\n";
  for (const auto& a : d.attitude) o << a.t << "," << a.roll << "," << a.pitch << "," << a.yaw << "\n";
  o.close();

  if (!open(mav0 / "height0" / "data.csv", o)) return ReadError{(mav0 / "height0/data.csv").string(), 0, "cannot write"};
  o << "#timestamp [ns],height [m]\n";
  for (const auto& h : d.height) o << h.t << "," << h.height << "\n";
  o.close();

  if (!d.imu.empty()) {
    fs::create_directories(mav0 / "imu0", ec);
    if (!open(mav0 / "imu0" / "data.csv", o)) return ReadError{(mav0 / "imu0/data.csv").string(), 0, "cannot write"};
    o << "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
         "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]\n";
    for (const auto& s : d.imu) {
      o << s.t << "," << s.gyro.x() << "," << s.gyro.y() << "," << s.gyro.z() << "," << s.accel.x() << ","
        << s.accel.y() << "," << s.accel.z() << "\n";
    }
    o.close();
  }
  if (!d.groundtruth.empty()) {
    fs::create_directories(mav0 / "state_groundtruth_estimate0", ec);
    if (!open(mav0 / "state_groundtruth_estimate0" / "data.csv", o)) {
      return ReadError{(mav0 / "state_groundtruth_estimate0/data.csv").string(), 0, "cannot write"};
    }
    o << "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z [], "
         "v_RS_R_x [m s^-1], v_RS_R_y [m s^-1], v_RS_R_z [m s^-1], b_w_RS_S_x [rad s^-1], b_w_RS_S_y [rad s^-1], "
         "b_w_RS_S_z [rad s^-1], b_a_RS_S_x [m s^-2], b_a_RS_S_y [m s^-2], b_a_RS_S_z [m s^-2]\n";
    const auto& g = d.groundtruth;
    for (std::size_t i = 0; i < g.size(); ++i) {
      // Velocity by central difference (one-sided at the ends); biases unknown, written as 0.
      const std::size_t a = i > 0 ? i - 1 : i;
      const std::size_t b = i + 1 < g.size() ? i + 1 : i;
      const double dt = to_seconds(g[b].t - g[a].t);
      const Eigen::Vector3d v = dt > 0 ? Eigen::Vector3d((g[b].p - g[a].p) / dt) : Eigen::Vector3d::Zero();
      o << g[i].t << "," << g[i].p.x() << "," << g[i].p.y() << "," << g[i].p.z() << "," << g[i].q.w() << ","
        << g[i].q.x() << "," << g[i].q.y() << "," << g[i].q.z() << "," << v.x() << "," << v.y() << "," << v.z()
        << ",0,0,0,0,0,0\n";
    }
    o.close();
  }
  if (d.laser.present) {
    fs::create_directories(mav0 / "scan0", ec);
    if (!open(mav0 / "scan0" / "sensor.yaml", o)) return ReadError{(mav0 / "scan0/sensor.yaml").string(), 0, "cannot write"};
    o << laser_yaml(d.laser);
    o.close();
    if (!open(mav0 / "scan0" / "data.csv", o)) return ReadError{(mav0 / "scan0/data.csv").string(), 0, "cannot write"};
    o << "#timestamp [ns], r_0 .. r_" << d.laser.beams - 1 << " [mm] (0: no return)\n";
    std::string line;
    for (const ScanRecord& s : d.scans) {
      if (s.ranges.size() != static_cast<std::size_t>(d.laser.beams)) {
        return ReadError{(mav0 / "scan0/data.csv").string(), 0,
                         "a scan holds " + std::to_string(s.ranges.size()) + " ranges, sensor.yaml says " +
                             std::to_string(d.laser.beams)};
      }
      line = std::to_string(s.t);
      for (const float r : s.ranges) {
        line += ',';
        const bool none = !std::isfinite(r) || r <= 0.0f;
        const std::int64_t mm = none ? 0 : std::min<std::int64_t>(std::llround(static_cast<double>(r) * 1e3), kMaxRangeMm);
        line += std::to_string(mm);
      }
      line += '\n';
      o << line;
    }
    o.close();
  }
  if (!d.tracker.empty()) {
    fs::create_directories(mav0 / "tracker0", ec);
    if (!open(mav0 / "tracker0" / "data.csv", o)) return ReadError{(mav0 / "tracker0/data.csv").string(), 0, "cannot write"};
    o << "#timestamp [ns],arrival [ns],p_x [m],p_y [m],p_z [m],sigma [m]\n";
    for (const TrackerFix& f : d.tracker) {
      o << f.t << "," << f.arrival << "," << f.p.x() << "," << f.p.y() << "," << f.p.z() << "," << f.sigma << "\n";
    }
    o.close();
  }
  if (!d.baro.empty()) {
    fs::create_directories(mav0 / "baro0", ec);
    if (!open(mav0 / "baro0" / "data.csv", o)) return ReadError{(mav0 / "baro0/data.csv").string(), 0, "cannot write"};
    o << "#timestamp [ns],height [m]\n";
    for (const BaroSample& b : d.baro) o << b.t << "," << b.height << "\n";
    o.close();
  }
  if (!o) return ReadError{mav0.string(), 0, "write failed"};
  return true;
}

}  // namespace hal::replay

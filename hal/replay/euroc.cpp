#include "hal/replay/euroc.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "hal/replay/angle_repair.hpp"
#include "hal/replay/stream_reader.hpp"

namespace fs = std::filesystem;

namespace hal::replay {
namespace {

// The subset of YAML that sensor.yaml uses: "key: scalar", "key: [a, b, ...]"
// (possibly over several lines) and one level of nested mapping ("T_BS:" then
// indented "data: [...]"), stored flat as "T_BS.data".
struct YamlValue {
  std::string text;
  int line = 0;
};

Result<std::map<std::string, YamlValue>> parse_flat_yaml(const std::string& file) {
  auto lines = read_lines(file);
  if (!lines) return lines.error();
  std::map<std::string, YamlValue> out;
  std::string parent;
  const auto& ls = lines.value();
  for (std::size_t i = 0; i < ls.size(); ++i) {
    std::string text = ls[i].text;
    if (const auto hash = text.find('#'); hash != std::string::npos) text.resize(hash);
    if (text.find_first_not_of(" \t") == std::string::npos) continue;
    if (text.rfind("%YAML", 0) == 0 || text.rfind("---", 0) == 0) continue;
    const bool indented = text[0] == ' ' || text[0] == '\t';
    const auto colon = text.find(':');
    if (colon == std::string::npos) return ReadError{file, ls[i].number, "expected 'key: value'"};
    auto trim = [](std::string s) {
      const auto a = s.find_first_not_of(" \t");
      if (a == std::string::npos) return std::string{};
      const auto b = s.find_last_not_of(" \t");
      return s.substr(a, b - a + 1);
    };
    const std::string key = trim(text.substr(0, colon));
    std::string value = trim(text.substr(colon + 1));
    if (key.empty()) return ReadError{file, ls[i].number, "empty key"};
    const int number = ls[i].number;
    if (!value.empty() && value.front() == '[') {
      while (value.find(']') == std::string::npos) {
        if (++i >= ls.size()) return ReadError{file, number, "unterminated list '[' for key '" + key + "'"};
        std::string more = ls[i].text;
        if (const auto hash = more.find('#'); hash != std::string::npos) more.resize(hash);
        value += " " + trim(more);
      }
    }
    if (!indented) {
      if (value.empty()) {
        parent = key;
        continue;
      }
      parent.clear();
      out[key] = {value, number};
    } else {
      if (parent.empty()) return ReadError{file, number, "indented key '" + key + "' without a parent"};
      out[parent + "." + key] = {value, number};
    }
  }
  return out;
}

Result<std::vector<double>> yaml_list(const std::string& file, const std::map<std::string, YamlValue>& y,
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

}  // namespace

Result<CameraCalibration> read_camera_yaml(const std::string& file) {
  auto parsed = parse_flat_yaml(file);
  if (!parsed) return parsed.error();
  const auto& y = parsed.value();
  CameraCalibration c;
  auto tbs = yaml_list(file, y, "T_BS.data", 16);
  if (!tbs) return tbs.error();
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int k = 0; k < 4; ++k) m(r, k) = tbs.value()[static_cast<std::size_t>(r * 4 + k)];
  const Eigen::Matrix3d R = m.topLeftCorner<3, 3>();
  if ((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0.0 ||
      m.row(3).head<3>().norm() > 1e-9 || std::abs(m(3, 3) - 1.0) > 1e-9) {
    return ReadError{file, y.at("T_BS.data").line, "T_BS is not a rigid transform"};
  }
  c.T_BS.linear() = R;
  c.T_BS.translation() = m.topRightCorner<3, 1>();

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

Result<Dataset> read_euroc(const std::string& path) {
  Dataset d;
  d.format = DatasetFormat::kEuroc;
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

  auto att = read_table((mav0 / "attitude0" / "data.csv").string(), {"#", TimestampUnit::kNanoseconds, 3},
                        [&](TimeNs t, const std::vector<double>& v) {
                          d.attitude.push_back({t, v[0], v[1], v[2]});
                          return std::string{};
                        });
  if (!att) return att.error();

  auto hgt = read_table((mav0 / "height0" / "data.csv").string(), {"#", TimestampUnit::kNanoseconds, 1},
                        [&](TimeNs t, const std::vector<double>& v) {
                          if (v[0] < 0.0) return std::string("negative height");
                          d.height.push_back({t, v[0]});
                          return std::string{};
                        });
  if (!hgt) return hgt.error();

  if (fs::exists(mav0 / "imu0" / "data.csv")) {
    auto imu = read_table((mav0 / "imu0" / "data.csv").string(), {"#", TimestampUnit::kNanoseconds, 6},
                          [&](TimeNs t, const std::vector<double>& v) {
                            d.imu.push_back({t, {v[0], v[1], v[2]}, {v[3], v[4], v[5]}});
                            return std::string{};
                          });
    if (!imu) return imu.error();
  }
  if (fs::exists(mav0 / "state_groundtruth_estimate0" / "data.csv")) {
    auto gt = read_table((mav0 / "state_groundtruth_estimate0" / "data.csv").string(),
                         {"#", TimestampUnit::kNanoseconds, 7}, [&](TimeNs t, const std::vector<double>& v) {
                           const Eigen::Quaterniond q(v[3], v[4], v[5], v[6]);
                           if (std::abs(q.norm() - 1.0) > 1e-3) return std::string("quaternion is not unit length");
                           d.groundtruth.push_back({t, {v[0], v[1], v[2]}, q.normalized()});
                           return std::string{};
                         });
    if (!gt) return gt.error();
  }

  // Onboard yaw may wrap; a sample no motion can produce is bridged over.
  std::vector<TimeNs> ts;
  std::vector<double> yaw;
  for (const auto& a : d.attitude) {
    ts.push_back(a.t);
    yaw.push_back(a.yaw);
  }
  const auto rep = repair_angle_series(ts, yaw, nullptr, AngleRepairOptions{});
  if (rep.replaced > 0) {
    for (std::size_t k = 0; k < yaw.size(); ++k) d.attitude[k].yaw = yaw[k];
    d.repairs.push_back("attitude0 yaw: " + std::to_string(rep.replaced) + " impossible samples bridged");
  }
  return d;
}

std::string camera_yaml(const CameraCalibration& c) {
  std::ostringstream o;
  o.precision(17);
  o << "# Ground camera (inspection-mav). Frames and units: docs/datasets.md\n"
    << "sensor_type: camera\ncomment: downward camera\n"
    << "T_BS:\n  cols: 4\n  rows: 4\n  data: [";
  const Eigen::Matrix4d m = c.T_BS.matrix();
  for (int r = 0; r < 4; ++r) {
    for (int k = 0; k < 4; ++k) o << m(r, k) << (r == 3 && k == 3 ? "" : ", ");
    if (r < 3) o << "\n         ";
  }
  o << "]\n"
    << "rate_hz: " << c.rate_hz << "\n"
    << "resolution: [" << c.width << ", " << c.height << "]\n"
    << "camera_model: pinhole\n"
    << "intrinsics: [" << c.fu << ", " << c.fv << ", " << c.cu << ", " << c.cv << "]\n"
    << "distortion_model: radial-tangential\n"
    << "distortion_coefficients: [" << c.k1 << ", " << c.k2 << ", " << c.p1 << ", " << c.p2 << "]\n";
  return o.str();
}

Result<bool> write_euroc(const std::string& path, const Dataset& d,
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
  if (!o) return ReadError{mav0.string(), 0, "write failed"};
  return true;
}

}  // namespace hal::replay

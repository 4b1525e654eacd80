#include "hal/replay/sfly.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "hal/replay/angle_repair.hpp"
#include "hal/replay/interpolation.hpp"
#include "hal/replay/stream_reader.hpp"

namespace fs = std::filesystem;

namespace hal::replay {

Eigen::Isometry3d sfly_default_T_BS() {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Columns: camera x, y, z in the body frame.
  T.linear() << 0, -1, 0,  //
      -1, 0, 0,            //
      0, 0, -1;
  return T;
}

kit::Result<Dataset> read_sfly(const std::string& path, const std::string& sequence_in, const ReadOptions& options) {
  const fs::path root(path);
  std::string seq = sequence_in;
  if (seq.empty()) {
    std::vector<std::string> found;
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(root, ec)) {
      const std::string name = e.path().filename().string();
      if (name.rfind("imu_", 0) == 0 && name.size() > 8 && name.substr(name.size() - 4) == ".txt") {
        found.push_back(name.substr(4, name.size() - 8));
      }
    }
    if (ec) return ReadError{path, 0, "cannot list folder: " + ec.message()};
    if (found.empty()) return ReadError{path, 0, "no imu_<seq>.txt in this folder"};
    if (found.size() > 1) return ReadError{path, 0, "several sequences here; name one"};
    seq = found[0];
  }
  Dataset d;
  d.format = DatasetFormat::sfly;
  d.root = path;

  // IMU log.
  std::vector<TimeNs> imu_t;
  std::vector<double> imu_yaw;
  const std::string imu_file = (root / ("imu_" + seq + ".txt")).string();
  auto imu = read_table(imu_file, {"%", TimestampUnit::seconds, 9}, [&](TimeNs t, const std::vector<double>& v) {
    if (std::abs(v[6]) > 3.5 || std::abs(v[7]) > 3.5) return std::string("roll/pitch out of range (radians expected)");
    d.imu.push_back({t, {v[3], v[4], v[5]}, {-v[0], -v[1], -v[2]}});
    d.attitude.push_back({t, v[6], v[7], v[8]});
    imu_t.push_back(t);
    imu_yaw.push_back(v[8]);
    return std::string{};
  });
  if (!imu) return imu.error();

  // Vicon log.
  std::vector<TimeNs> vt;
  std::vector<double> roll, pitch, yaw, yaw_rate;
  std::vector<Eigen::Vector3d> pos;
  const std::string vicon_file = (root / ("vicon_" + seq + ".txt")).string();
  auto vicon = read_table(vicon_file, {"%", TimestampUnit::seconds, 9}, [&](TimeNs t, const std::vector<double>& v) {
    vt.push_back(t);
    pos.emplace_back(v[0], v[1], v[2]);
    roll.push_back(v[3]);
    pitch.push_back(v[4]);
    yaw.push_back(v[5]);
    // Euler yaw rate from the body rates: (q sin r + w cos r) / cos p.
    const double cp = std::cos(v[4]);
    yaw_rate.push_back(std::abs(cp) > 1e-3 ? (v[7] * std::sin(v[3]) + v[8] * std::cos(v[3])) / cp : v[8]);
    return std::string{};
  });
  if (!vicon) return vicon.error();

  // The Vicon yaw's resampling ringing lasts ~20 samples either side of the wrap.
  AngleRepairOptions vicon_opts;
  vicon_opts.margin = 20;
  // Repaired in place, or (repair off) on copies only to say what was found.
  const bool fix = options.repair_angles;
  std::vector<double> vicon_copy = fix ? std::vector<double>{} : yaw;
  const auto vrep = repair_angle_series(vt, fix ? yaw : vicon_copy, &yaw_rate, vicon_opts);
  if (vrep.flagged > 0) d.repairs.push_back(repair_text(vicon_file + " yaw", vrep, fix));
  const auto irep = repair_angle_series(imu_t, imu_yaw, nullptr, AngleRepairOptions{});
  if (irep.flagged > 0) {
    if (fix) {
      for (std::size_t k = 0; k < imu_yaw.size(); ++k) d.attitude[k].yaw = imu_yaw[k];
    }
    d.repairs.push_back(repair_text(imu_file + " yaw", irep, fix));
  }
  for (std::size_t k = 0; k < vt.size(); ++k) {
    d.groundtruth.push_back({vt[k], pos[k], quaternion_from_rpy(roll[k], pitch[k], yaw[k])});
    d.height.push_back({vt[k], pos[k].z()});
  }

  // Camera.
  d.camera.width = 752;
  d.camera.height = 480;
  d.camera.rate_hz = 20.0;
  d.camera.T_BS = sfly_default_T_BS();
  const fs::path kfile = root / "camIntrinsicDown.txt";
  const fs::path list = root / ("imagesUndistort_" + seq + ".txt");
  if (fs::exists(kfile)) {
    auto lines = read_lines(kfile.string());
    if (!lines) return lines.error();
    std::vector<double> k;
    for (const auto& l : lines.value()) {
      if (is_comment_or_blank(l.text, "%#")) continue;
      auto row = parse_numeric_row(kfile.string(), l, 0, 1);
      if (!row) return row.error();
      k.insert(k.end(), row.value().begin(), row.value().end());
    }
    if (k.size() != 9) return ReadError{kfile.string(), 0, "expected 9 numbers (3x3 K), found " + std::to_string(k.size())};
    if (k[0] <= 0 || k[4] <= 0 || std::abs(k[8] - 1.0) > 1e-6) {
      return ReadError{kfile.string(), 0, "not a camera matrix (K[0][0], K[1][1] > 0, K[2][2] = 1)"};
    }
    d.camera.fu = k[0];
    d.camera.fv = k[4];
    d.camera.cu = k[2];
    d.camera.cv = k[5];
  } else if (fs::exists(list)) {
    return ReadError{kfile.string(), 0, "missing (needed with images)"};
  }
  if (fs::exists(list)) {
    const fs::path dir = root / ("imagesUndistort_" + seq);
    if (!fs::is_directory(dir)) return ReadError{dir.string(), 0, "missing image folder"};
    std::vector<std::string> sorted;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (e.is_regular_file()) sorted.push_back(e.path().string());
    }
    std::sort(sorted.begin(), sorted.end());
    auto lines = read_lines(list.string());
    if (!lines) return lines.error();
    TimeNs last = -1;
    for (const auto& l : lines.value()) {
      if (is_comment_or_blank(l.text, "%#")) continue;
      const auto f = split_fields(l.text);
      const auto t = parse_timestamp_seconds(f[0]);
      if (!t) return ReadError{list.string(), l.number, "bad timestamp '" + std::string(f[0]) + "'"};
      if (*t <= last) return ReadError{list.string(), l.number, "timestamp does not increase"};
      last = *t;
      std::string file;
      if (f.size() >= 2) {
        file = (dir / std::string(f[1])).string();
      } else if (d.frames.size() < sorted.size()) {
        file = sorted[d.frames.size()];  // the k-th file in name order
      } else {
        return ReadError{list.string(), l.number, "more timestamps than images in " + dir.string()};
      }
      if (!fs::is_regular_file(file)) return ReadError{list.string(), l.number, "image file missing: " + file};
      d.frames.push_back({*t, file});
    }
    if (d.frames.size() >= 2) {
      const double span = to_seconds(d.frames.back().t - d.frames.front().t);
      if (span > 0) d.camera.rate_hz = static_cast<double>(d.frames.size() - 1) / span;
    }
  }
  return d;
}

}  // namespace hal::replay

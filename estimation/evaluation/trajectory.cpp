#include "estimation/evaluation/trajectory.hpp"

#include <charconv>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace estimation::evaluation {

double yaw_of(const Eigen::Quaterniond& q) {
  const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
  return std::atan2(R(1, 0), R(0, 0));
}

StampedPose pose_from_xyz_rpy(TimeNs t, double x, double y, double z, double roll, double pitch, double yaw) {
  StampedPose s;
  s.t = t;
  s.p = {x, y, z};
  s.q = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                           Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                           Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  return s;
}

hal::kit::Status write_tum(const std::string& path, const Trajectory& trajectory) {
  using hal::kit::Errc;
  using hal::kit::Error;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return Error(Errc::io, path, 0, "cannot open for writing");
  std::fprintf(f, "# timestamp tx ty tz qx qy qz qw\n");
  for (const auto& s : trajectory) {
    const std::int64_t sec = s.t / hal::kNsPerS;
    const std::int64_t ns = s.t % hal::kNsPerS;
    const Eigen::Quaterniond q = s.q.normalized();
    std::fprintf(f, "%" PRId64 ".%09" PRId64 " %.9f %.9f %.9f %.9f %.9f %.9f %.9f\n", sec, ns, s.p.x(), s.p.y(),
                 s.p.z(), q.x(), q.y(), q.z(), q.w());
  }
  const bool ok = std::fflush(f) == 0;
  std::fclose(f);
  if (!ok) return Error(Errc::io, path, 0, "write failed");
  return {};
}

namespace {

bool parse_seconds_ns(const std::string& text, TimeNs& out) {
  const auto dot = text.find('.');
  const std::string whole = text.substr(0, dot);
  std::int64_t s = 0;
  const auto [p, ec] = std::from_chars(whole.data(), whole.data() + whole.size(), s);
  if (ec != std::errc{} || p != whole.data() + whole.size() || whole.empty() || s < 0) return false;
  std::int64_t ns = 0, scale = 100'000'000;
  if (dot != std::string::npos) {
    for (std::size_t i = dot + 1; i < text.size(); ++i) {
      const char c = text[i];
      if (c < '0' || c > '9') return false;
      ns += (c - '0') * scale;
      scale /= 10;
    }
  }
  out = s * hal::kNsPerS + ns;
  return true;
}

}  // namespace

hal::kit::Result<Trajectory> read_tum(const std::string& path) {
  using hal::kit::Errc;
  using hal::kit::Error;
  Trajectory trajectory;
  std::ifstream in(path);
  if (!in) return Error(Errc::not_found, path, 0, "cannot open file");
  std::string text;
  int n = 0;
  while (std::getline(in, text)) {
    ++n;
    const auto first = text.find_first_not_of(" \t\r");
    if (first == std::string::npos || text[first] == '#') continue;
    std::istringstream fields(text);
    std::string stamp;
    fields >> stamp;
    double v[7];
    bool good = true;
    for (double& x : v) {
      if (!(fields >> x) || !std::isfinite(x)) good = false;
    }
    std::string extra;
    if (fields >> extra) good = false;
    StampedPose s;
    if (!good || !parse_seconds_ns(stamp, s.t)) {
      return Error(Errc::invalid_data, path, n, "expected 'timestamp tx ty tz qx qy qz qw'");
    }
    s.p = {v[0], v[1], v[2]};
    s.q = Eigen::Quaterniond(v[6], v[3], v[4], v[5]);
    if (std::abs(s.q.norm() - 1.0) > 1e-3) return Error(Errc::invalid_data, path, n, "quaternion is not unit length");
    s.q.normalize();
    if (!trajectory.empty() && s.t <= trajectory.back().t) {
      return Error(Errc::invalid_data, path, n, "timestamp does not increase");
    }
    trajectory.push_back(s);
  }
  return trajectory;
}

}  // namespace estimation::evaluation

#pragma once
// What one capture is: the pixels (a view, 8-bit grey) and the record that
// tags them. Plain data of fixed size (the text fields are fixed arrays), so
// a loop can fill one and hand it to the capture worker without touching the
// heap. Frames and units as in DESIGN.md: world W z up with the floor at
// z = 0, R_WB = Rz(yaw) Ry(pitch) Rx(roll), time in ns of the vehicle's
// monotonic clock.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include <Eigen/Core>

#include "hal/time.hpp"

namespace payload::catalog {

// A short text of fixed capacity (NUL-terminated). assign() refuses a text
// that does not fit rather than cutting it: a mission name cut short would
// tag the image with another mission.
template <std::size_t N>
struct FixedText {
  std::array<char, N> chars{};
  static constexpr std::size_t kCapacity = N - 1;
  bool assign(std::string_view text) noexcept {
    if (text.size() > kCapacity || text.find('\0') != std::string_view::npos) return false;
    for (std::size_t i = 0; i < text.size(); ++i) chars[i] = text[i];
    chars[text.size()] = '\0';
    return true;
  }
  std::string_view view() const noexcept {
    std::size_t n = 0;
    while (n < N && chars[n] != '\0') ++n;
    return {chars.data(), n};
  }
};

struct CaptureRecord {
  hal::TimeNs t = 0;        // the frame's exposure time (vehicle monotonic clock)
  std::int64_t wall_ns = 0; // UTC (CLOCK_REALTIME) when the vehicle knows it, else 0
  // The pose at t: body origin in W [m] and attitude [rad].
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  // Covariance of (x, y, z, yaw) from the fusion [m^2, m rad, rad^2]: rows
  // and columns 0, 1, 2, 6 of FusedEstimate::covariance (x y z vx vy vz yaw).
  // Roll and pitch are the autopilot's; the fusion keeps no covariance of them.
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  bool position_valid = false;
  FixedText<96> sources;       // fusion sources in use, comma separated ("laser,mirror_height,tracker")
  FixedText<32> camera;        // which camera ("down")
  hal::TimeNs exposure_ns = 0; // exposure the frame was taken with
  std::int32_t gain = 0;       // the camera's gain setting (device units)
  std::uint32_t sequence = 0;  // the camera's frame sequence number
  FixedText<64> mission;       // mission name
  std::int32_t item = -1;      // the mission item (waypoint index) that asked for the capture
};

// A capture the worker stored: its catalog id and its record, for whoever
// reports captures (the ground link's CAMERA_IMAGE_CAPTURED).
struct StoredCapture {
  std::int64_t id = 0;
  CaptureRecord record;
};

// 8-bit grey pixels, row after row; stride >= width bytes.
struct GreyImageView {
  const std::uint8_t* data = nullptr;
  std::uint32_t width = 0;
  std::uint32_t height = 0;
  std::uint32_t stride = 0;
};

}  // namespace payload::catalog

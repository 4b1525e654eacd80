#pragma once
// A 2D world of wall segments and a ray caster that makes URG-like scans of it
// from a known pose: the independent source of truth for the laser tests.
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <Eigen/Core>

namespace laser_test {

struct Segment {
  Eigen::Vector2d a, b;
};

// A rectangular hold bay with a few frames (boxes) along its walls.
inline std::vector<Segment> room(double w = 8.0, double h = 5.0) {
  std::vector<Segment> s = {{{0, 0}, {w, 0}}, {{w, 0}, {w, h}}, {{w, h}, {0, h}}, {{0, h}, {0, 0}}};
  auto box = [&](double x0, double y0, double x1, double y1) {
    s.push_back({{x0, y0}, {x1, y0}});
    s.push_back({{x1, y0}, {x1, y1}});
    s.push_back({{x1, y1}, {x0, y1}});
    s.push_back({{x0, y1}, {x0, y0}});
  };
  box(2.0, 0.0, 2.3, 0.6);   // web frames on the walls
  box(5.5, 4.5, 5.8, 5.0);
  box(7.4, 2.0, 8.0, 2.3);
  box(3.5, 2.2, 3.9, 2.6);   // a pillar
  return s;
}

// Two parallel walls, 2 m apart, far longer than the scanner's range.
inline std::vector<Segment> corridor() { return {{{-50, -1}, {50, -1}}, {{-50, 1}, {50, 1}}}; }

inline double cast(const std::vector<Segment>& world, const Eigen::Vector2d& o, const Eigen::Vector2d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : world) {
    const Eigen::Vector2d e = s.b - s.a;
    const double den = d.x() * e.y() - d.y() * e.x();
    if (std::abs(den) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / den;
    const double u = (w.x() * d.y() - w.y() * d.x()) / den;
    if (t > 0 && u >= 0 && u <= 1 && t < best) best = t;
  }
  return best;
}

struct UrgModel {
  int beams = 769;
  double angle_min = -(384.0 / 1024.0) * 2 * 3.14159265358979323846;  // step 0
  double angle_increment = 2 * 3.14159265358979323846 / 1024.0;
  int first_valid = 44, last_valid = 725;
  double max_range = 5.6;
};

// Ranges seen by a level scanner at body pose (x, y, yaw) with the scanner
// at the body origin; noise_sigma in metres; 0 outside the valid steps and
// beyond max range (the URG's "no echo").
inline std::vector<float> scan(const std::vector<Segment>& world, double x, double y, double yaw,
                               double noise_sigma = 0.0, unsigned seed = 1, const UrgModel& m = {}) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_sigma > 0 ? noise_sigma : 1.0);
  std::vector<float> r(static_cast<std::size_t>(m.beams), 0.0f);
  for (int i = m.first_valid; i <= m.last_valid; ++i) {
    const double a = yaw + m.angle_min + m.angle_increment * i;
    double range = cast(world, {x, y}, {std::cos(a), std::sin(a)});
    if (!std::isfinite(range) || range > m.max_range) continue;
    if (noise_sigma > 0) range += noise(rng);
    r[static_cast<std::size_t>(i)] = static_cast<float>(range);
  }
  return r;
}

}  // namespace laser_test

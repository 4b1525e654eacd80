#include "hal/sim/laser/cargo_hold.hpp"

#include <algorithm>
#include <cmath>

#include "hal/kit/random.hpp"

namespace hal::sim::laser {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-9;

// Entry of a ray into an axis-aligned box (slab method). Returns false when
// it misses or starts inside.
bool enter_box(const Box& b, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& s, Eigen::Vector3d& n) {
  double near = -kInf, far = kInf;
  int axis = -1;
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < b.lo[a] || o[a] > b.hi[a]) return false;
      continue;
    }
    double t0 = (b.lo[a] - o[a]) / d[a];
    double t1 = (b.hi[a] - o[a]) / d[a];
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > near) {
      near = t0;
      axis = a;
    }
    far = std::min(far, t1);
    if (near > far) return false;
  }
  if (axis < 0 || near <= kEps) return false;  // behind, or the origin is inside
  s = near;
  n = Eigen::Vector3d::Zero();
  n[axis] = d[axis] > 0 ? -1.0 : 1.0;
  return true;
}

bool enter_pillar(const Pillar& p, double ceiling, const Eigen::Vector3d& o, const Eigen::Vector3d& d, double& s,
                  Eigen::Vector3d& n) {
  const Eigen::Vector2d w = o.head<2>() - p.centre;
  const Eigen::Vector2d dx = d.head<2>();
  const double a = dx.squaredNorm();
  if (a < 1e-15) return false;
  const double b = w.dot(dx);
  const double c = w.squaredNorm() - p.radius * p.radius;
  if (c <= 0.0) return false;  // inside
  const double disc = b * b - a * c;
  if (disc < 0.0) return false;
  const double t = (-b - std::sqrt(disc)) / a;
  if (t <= kEps) return false;
  const double z = o.z() + t * d.z();
  if (z < 0.0 || z > ceiling) return false;
  s = t;
  const Eigen::Vector2d q = w + t * dx;
  n = Eigen::Vector3d(q.x(), q.y(), 0.0) / p.radius;
  return true;
}

}  // namespace

RayHit cast_ray(const CargoHold& h, const Eigen::Vector3d& o, const Eigen::Vector3d& d) {
  RayHit best;
  if (o.x() <= h.x0 || o.x() >= h.x1 || o.y() <= h.y0 || o.y() >= h.y1 || o.z() <= 0.0 || o.z() >= h.ceiling) {
    return best;
  }
  // The inside of the hold: the ray leaves it through a wall, the floor or the ceiling.
  const double lo[3] = {h.x0, h.y0, 0.0};
  const double hi[3] = {h.x1, h.y1, h.ceiling};
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) continue;
    const double t = d[a] > 0 ? (hi[a] - o[a]) / d[a] : (lo[a] - o[a]) / d[a];
    if (t < best.range) {
      best.range = t;
      best.normal = Eigen::Vector3d::Zero();
      best.normal[a] = d[a] > 0 ? -1.0 : 1.0;
    }
  }
  double s = 0.0;
  Eigen::Vector3d n;
  for (const auto* list : {&h.frames, &h.clutter, &h.plates}) {
    for (const Box& b : *list) {
      if (enter_box(b, o, d, s, n) && s < best.range) {
        best.range = s;
        best.normal = n;
      }
    }
  }
  for (const Pillar& p : h.pillars) {
    if (enter_pillar(p, h.ceiling, o, d, s, n) && s < best.range) {
      best.range = s;
      best.normal = n;
    }
  }
  return best;
}

CargoHold make_hold(const HoldSpec& spec, const std::vector<Eigen::Vector3d>& path) {
  kit::Random rng(spec.seed * 0x9e3779b97f4a7c15ULL + 0x1a5e4);  // the same hold on every platform
  auto uniform = [&](double a, double b) { return rng.uniform(a, b); };

  Eigen::Vector3d lo(0, 0, 0), hi(0, 0, 0);
  if (!path.empty()) {
    lo = hi = path.front();
    for (const auto& p : path) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  }
  CargoHold h;
  h.x0 = lo.x() - spec.margin - uniform(-spec.margin_jitter, spec.margin_jitter);
  h.x1 = hi.x() + spec.margin + uniform(-spec.margin_jitter, spec.margin_jitter);
  h.y0 = lo.y() - spec.margin - uniform(-spec.margin_jitter, spec.margin_jitter);
  h.y1 = hi.y() + spec.margin + uniform(-spec.margin_jitter, spec.margin_jitter);
  h.ceiling = std::max(spec.ceiling, hi.z() + 1.5);

  // Web frames along the four walls: a rib every frame_spacing (+- jitter),
  // standing frame_depth (+- jitter) out of the wall, floor to ceiling.
  auto ribs = [&](double from, double to, auto make) {
    double u = from + uniform(0.2, spec.frame_spacing);
    while (u + spec.frame_thickness < to) {
      const double depth = spec.frame_depth + uniform(-spec.frame_depth_jitter, spec.frame_depth_jitter);
      h.frames.push_back(make(u, u + spec.frame_thickness, depth));
      u += spec.frame_spacing + uniform(-spec.frame_spacing_jitter, spec.frame_spacing_jitter);
    }
  };
  const double c = h.ceiling;
  ribs(h.x0, h.x1, [&](double a, double b, double dep) { return Box{{a, h.y0, 0}, {b, h.y0 + dep, c}}; });
  ribs(h.x0, h.x1, [&](double a, double b, double dep) { return Box{{a, h.y1 - dep, 0}, {b, h.y1, c}}; });
  ribs(h.y0, h.y1, [&](double a, double b, double dep) { return Box{{h.x0, a, 0}, {h.x0 + dep, b, c}}; });
  ribs(h.y0, h.y1, [&](double a, double b, double dep) { return Box{{h.x1 - dep, a, 0}, {h.x1, b, c}}; });

  // Pillars and clutter: in the band between the flight's extent (kept clear)
  // and the frames. Rejection sampling; a hold too small for them gets fewer.
  const double inner = spec.frame_depth + spec.frame_depth_jitter + 0.1;
  const Eigen::Vector2d clear_lo = lo.head<2>() - Eigen::Vector2d::Constant(spec.keep_clear);
  const Eigen::Vector2d clear_hi = hi.head<2>() + Eigen::Vector2d::Constant(spec.keep_clear);
  auto free_spot = [&](double half, Eigen::Vector2d& at) {
    for (int attempt = 0; attempt < 200; ++attempt) {
      at = {uniform(h.x0 + inner + half, h.x1 - inner - half), uniform(h.y0 + inner + half, h.y1 - inner - half)};
      const bool in_clear = at.x() + half > clear_lo.x() && at.x() - half < clear_hi.x() &&
                            at.y() + half > clear_lo.y() && at.y() - half < clear_hi.y();
      if (in_clear) continue;
      bool overlaps = false;
      for (const Pillar& p : h.pillars) overlaps |= (p.centre - at).norm() < p.radius + half + 0.2;
      for (const Box& b : h.clutter) {
        overlaps |= at.x() + half + 0.2 > b.lo.x() && at.x() - half - 0.2 < b.hi.x() && at.y() + half + 0.2 > b.lo.y() &&
                    at.y() - half - 0.2 < b.hi.y();
      }
      if (!overlaps) return true;
    }
    return false;
  };
  for (int k = 0; k < spec.pillars; ++k) {
    const double r = uniform(0.12, 0.2);
    Eigen::Vector2d at;
    if (free_spot(r, at)) h.pillars.push_back({at, r});
  }
  for (int k = 0; k < spec.clutter; ++k) {
    const double wx = uniform(0.3, 0.7), wy = uniform(0.3, 0.7), z = uniform(0.2, 2.0);
    Eigen::Vector2d at;
    if (free_spot(0.5 * std::max(wx, wy), at)) {
      h.clutter.push_back({{at.x() - 0.5 * wx, at.y() - 0.5 * wy, 0.0}, {at.x() + 0.5 * wx, at.y() + 0.5 * wy, z}});
    }
  }
  // Plates under the flight path, centred on points of it where it is
  // airborne, together under at most max_plate_cover of those points (so a
  // hover is not spent over a plate).
  std::vector<Eigen::Vector2d> airborne;
  for (const auto& p : path) {
    if (p.z() > 0.5) airborne.push_back(p.head<2>());
  }
  std::vector<char> covered(airborne.size(), 0);
  std::size_t n_covered = 0;
  for (int k = 0; k < spec.floor_plates && !airborne.empty(); ++k) {
    for (int attempt = 0; attempt < 50; ++attempt) {
      const auto i = std::min(static_cast<std::size_t>(uniform(0.0, static_cast<double>(airborne.size()))),
                              airborne.size() - 1);
      const double wx = uniform(0.4, 0.8), wy = uniform(0.4, 0.8), z = uniform(0.05, 0.15);
      const Eigen::Vector2d at = airborne[i];
      const Box b{{at.x() - 0.5 * wx, at.y() - 0.5 * wy, 0.0}, {at.x() + 0.5 * wx, at.y() + 0.5 * wy, z}};
      auto under = [&](const Eigen::Vector2d& q) {
        return q.x() >= b.lo.x() && q.x() <= b.hi.x() && q.y() >= b.lo.y() && q.y() <= b.hi.y();
      };
      std::size_t more = 0;
      for (std::size_t j = 0; j < airborne.size(); ++j) more += (!covered[j] && under(airborne[j])) ? 1 : 0;
      if (static_cast<double>(n_covered + more) > spec.max_plate_cover * static_cast<double>(airborne.size())) continue;
      for (std::size_t j = 0; j < airborne.size(); ++j) covered[j] |= under(airborne[j]) ? 1 : 0;
      n_covered += more;
      h.plates.push_back(b);
      break;
    }
  }
  return h;
}

CargoHold make_hold_in_box(HoldSpec spec, const Eigen::Vector3d& box_min, const Eigen::Vector3d& box_max,
                           const std::vector<Eigen::Vector3d>& path) {
  // make_hold puts the walls `margin` beyond the extent of the path it is
  // given: hand it the box shrunk by the margin (and the ceiling minus the
  // 1.5 m it keeps above the path), plus the flight path clamped into that.
  spec.margin = 2.0;
  spec.margin_jitter = 0.0;
  spec.ceiling = 0.0;
  const Eigen::Vector3d lo(box_min.x() + spec.margin, box_min.y() + spec.margin, box_min.z());
  const Eigen::Vector3d hi(box_max.x() - spec.margin, box_max.y() - spec.margin, box_max.z() - 1.5);
  std::vector<Eigen::Vector3d> p;
  p.reserve(path.size() + 2);
  p.push_back(lo);
  p.push_back(hi);
  for (const auto& q : path) p.push_back(q.cwiseMax(lo).cwiseMin(hi));
  CargoHold h = make_hold(spec, p);
  h.x0 = box_min.x();
  h.x1 = box_max.x();
  h.y0 = box_min.y();
  h.y1 = box_max.y();
  h.ceiling = box_max.z();
  return h;
}

}  // namespace hal::sim::laser

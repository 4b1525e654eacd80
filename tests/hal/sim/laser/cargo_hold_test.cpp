#include <catch2/catch.hpp>
#include <cmath>

#include "hal/sim/laser/cargo_hold.hpp"

using namespace hal::sim::laser;

namespace {

// A bare 6 x 4 x 3 m hold: walls at x = 0 and 6, y = 0 and 4; no frames.
CargoHold bare() {
  CargoHold h;
  h.x0 = 0;
  h.x1 = 6;
  h.y0 = 0;
  h.y1 = 4;
  h.ceiling = 3;
  return h;
}

std::vector<Eigen::Vector3d> loop_path() {
  std::vector<Eigen::Vector3d> p;
  for (int k = 0; k < 200; ++k) {
    const double a = 2 * 3.14159265358979 * k / 200.0;
    p.emplace_back(2.0 * std::cos(a), 1.5 * std::sin(a), 1.2 + 0.3 * std::sin(3 * a));
  }
  return p;
}

}  // namespace

TEST_CASE("a ray inside a bare hold leaves it through the wall floor or ceiling it points at") {
  const CargoHold h = bare();
  const Eigen::Vector3d o(2, 1, 1);
  auto hit = cast_ray(h, o, Eigen::Vector3d::UnitX());
  CHECK(hit.range == Approx(4.0));
  CHECK(hit.normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  hit = cast_ray(h, o, -Eigen::Vector3d::UnitY());
  CHECK(hit.range == Approx(1.0));
  hit = cast_ray(h, o, -Eigen::Vector3d::UnitZ());
  CHECK(hit.range == Approx(1.0));
  CHECK(hit.normal.isApprox(Eigen::Vector3d(0, 0, 1)));
  hit = cast_ray(h, o, Eigen::Vector3d::UnitZ());
  CHECK(hit.range == Approx(2.0));
  // 45 degrees down toward +x: the floor 1 m below at sqrt(2).
  hit = cast_ray(h, o, Eigen::Vector3d(1, 0, -1).normalized());
  CHECK(hit.range == Approx(std::sqrt(2.0)));
  // Outside the hold nothing is seen.
  CHECK_FALSE(cast_ray(h, Eigen::Vector3d(7, 1, 1), -Eigen::Vector3d::UnitX()).hit());
}

TEST_CASE("frames pillars and clutter stop a ray before the wall behind them") {
  CargoHold h = bare();
  h.frames.push_back({{4.0, 0.0, 0.0}, {4.12, 0.3, 3.0}});  // a rib on the y = 0 wall
  h.pillars.push_back({{4.0, 2.0}, 0.2});
  h.clutter.push_back({{1.0, 3.0, 0.0}, {1.5, 3.5, 0.8}});
  // Along y = 0.2 toward +x the rib's face at x = 4.
  auto hit = cast_ray(h, Eigen::Vector3d(1, 0.2, 1), Eigen::Vector3d::UnitX());
  CHECK(hit.range == Approx(3.0));
  CHECK(hit.normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  // Along y = 2 the pillar's near side at x = 3.8.
  hit = cast_ray(h, Eigen::Vector3d(1, 2, 1), Eigen::Vector3d::UnitX());
  CHECK(hit.range == Approx(2.8));
  CHECK(hit.normal.isApprox(Eigen::Vector3d(-1, 0, 0)));
  // Straight down onto the clutter's top (0.8 m) instead of the floor.
  hit = cast_ray(h, Eigen::Vector3d(1.2, 3.2, 2), -Eigen::Vector3d::UnitZ());
  CHECK(hit.range == Approx(1.2));
  // Over the clutter (at 1 m height a horizontal ray passes above it).
  hit = cast_ray(h, Eigen::Vector3d(0.5, 3.2, 1.0), Eigen::Vector3d::UnitX());
  CHECK(hit.range == Approx(5.5));
}

TEST_CASE("a generated hold has its walls within scanner range of the flight and keeps the flight clear") {
  const auto path = loop_path();
  HoldSpec spec;
  const CargoHold h = make_hold(spec, path);
  // Walls 1.7-2.3 m beyond the extent (x in [-2, 2], y in [-1.5, 1.5]).
  CHECK(h.x0 <= -3.7);
  CHECK(h.x0 >= -4.3);
  CHECK(h.x1 >= 3.7);
  CHECK(h.x1 <= 4.3);
  CHECK(h.y0 <= -3.2);
  CHECK(h.y1 >= 3.2);
  CHECK(h.ceiling >= 4.0);
  // Frames every ~0.85 m along the perimeter.
  const double perimeter = 2 * ((h.x1 - h.x0) + (h.y1 - h.y0));
  CHECK(static_cast<double>(h.frames.size()) > 0.8 * perimeter / 0.95);
  CHECK(static_cast<double>(h.frames.size()) < 1.1 * perimeter / 0.75);
  for (const Box& f : h.frames) {
    const Eigen::Vector3d size = f.hi - f.lo;
    const double depth = std::max(size.x(), size.y());  // the other side is the 0.12 m thickness
    CHECK(std::min(size.x(), size.y()) == Approx(0.12));
    CHECK(depth >= 0.2);
    CHECK(depth <= 0.4);
    CHECK(f.lo.z() == 0.0);
    CHECK(f.hi.z() == h.ceiling);
  }
  REQUIRE(h.pillars.size() == 2);
  REQUIRE(h.clutter.size() == 4);
  REQUIRE(h.plates.size() == 2);
  // Nothing but the plates is in the way of the flight: a vertical ray at
  // every path point meets only the floor or a plate below it.
  int over_plates = 0;
  for (const auto& p : path) {
    const auto down = cast_ray(h, p, -Eigen::Vector3d::UnitZ());
    CHECK(down.range >= p.z() - 0.15 - 1e-9);
    CHECK(down.range <= p.z() + 1e-9);
    over_plates += down.range < p.z() - 1e-9 ? 1 : 0;
  }
  // ... and the plates lie under at most 15 % of it.
  CHECK(over_plates > 0);
  CHECK(over_plates <= 0.15 * static_cast<double>(path.size()));
  for (const Pillar& p : h.pillars) {
    // The extent (x +-2, y +-1.5) grown by keep_clear (0.5 m).
    const bool clear = p.centre.x() + p.radius <= -2.5 || p.centre.x() - p.radius >= 2.5 ||
                       p.centre.y() + p.radius <= -2.0 || p.centre.y() - p.radius >= 2.0;
    CHECK(clear);
  }
  for (const Box& b : h.clutter) {
    const bool clear = b.hi.x() <= -2.5 || b.lo.x() >= 2.5 || b.hi.y() <= -2.0 || b.lo.y() >= 2.0;
    CHECK(clear);
    CHECK(b.lo.z() == 0.0);
    CHECK(b.hi.z() <= 2.0);
  }
}

TEST_CASE("plates under a hover cover at most the stated fraction of it") {
  std::vector<Eigen::Vector3d> hover;
  for (int k = 0; k < 2000; ++k) {
    hover.emplace_back(0.4 * std::sin(0.013 * k), 0.4 * std::cos(0.021 * k), 1.2 + 0.2 * std::sin(0.005 * k));
  }
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    HoldSpec spec;
    spec.seed = seed;
    const CargoHold h = make_hold(spec, hover);
    int over = 0;
    for (const auto& p : hover) over += cast_ray(h, p, -Eigen::Vector3d::UnitZ()).range < p.z() - 1e-9 ? 1 : 0;
    CHECK(over <= 0.15 * 2000);
  }
}

TEST_CASE("the same seed generates the same hold and another seed a different one") {
  const auto path = loop_path();
  HoldSpec a;
  a.seed = 7;
  const CargoHold h1 = make_hold(a, path), h2 = make_hold(a, path);
  REQUIRE(h1.frames.size() == h2.frames.size());
  for (std::size_t i = 0; i < h1.frames.size(); ++i) {
    CHECK(h1.frames[i].lo == h2.frames[i].lo);
    CHECK(h1.frames[i].hi == h2.frames[i].hi);
  }
  CHECK(h1.x0 == h2.x0);
  CHECK(h1.pillars[0].centre == h2.pillars[0].centre);
  a.seed = 8;
  const CargoHold h3 = make_hold(a, path);
  CHECK(h3.x0 != h1.x0);
}

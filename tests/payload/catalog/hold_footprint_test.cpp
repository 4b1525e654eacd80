// A picture's footprint on the hold's floor and walls, worked out by hand
// for a pinhole camera looking straight down, mounted as
// firmware/vehicles/pelican.yaml mounts the downward camera (image x to the
// vehicle's right, image y to its back), in the 20 x 15 x 12 m hold.
//
// 200 x 100 px, f = 100 px, principal point in the middle: the corner rays
// leave at tan = 1 across image x (W's y at yaw 0) and 0.5 across image y
// (W's x). From h m up a level picture spans h either side in y and h / 2
// either side in x.
#include <catch2/catch.hpp>
#include <algorithm>
#include <cmath>

#include "payload/catalog/hold_footprint.hpp"

using namespace payload::catalog;

namespace {

DownCamera pinhole_down() {
  DownCamera c;
  c.model.fu = c.model.fv = 100.0;
  c.model.cu = 99.5;
  c.model.cv = 49.5;
  c.model.width = 200;
  c.model.height = 100;
  Eigen::Matrix3d R;
  R << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  c.T_BS.linear() = R;  // the camera at the body's origin
  return c;
}

Eigen::Isometry3d level_at(double x, double y, double z, double yaw = 0.0) {
  CaptureRecord r;
  r.position = Eigen::Vector3d(x, y, z);
  r.yaw = yaw;
  return body_pose(r);
}

const SurfaceFootprint* on(const std::vector<SurfaceFootprint>& f, Surface s) {
  for (const auto& x : f) {
    if (x.surface == s) return &x;
  }
  return nullptr;
}

// True if the polygon has a corner within 1e-9 of p.
bool has_corner(const SurfaceFootprint& f, double u, double v) {
  return std::any_of(f.polygon.begin(), f.polygon.end(),
                     [&](const Eigen::Vector2d& c) { return (c - Eigen::Vector2d(u, v)).norm() < 1e-9; });
}

}  // namespace

TEST_CASE("a level picture low in the middle of the hold lands on the floor only, the rectangle the rays give",
          "[catalog][footprint][walls]") {
  const auto f = hold_footprints(pinhole_down(), level_at(10, 7.5, 2), HoldBox{});
  REQUIRE(f.size() == 1);
  REQUIRE(f[0].surface == Surface::floor);
  CHECK(f[0].polygon.size() == 4);
  CHECK(f[0].area == Approx(2.0 * 4.0));
  CHECK(has_corner(f[0], 9, 5.5));
  CHECK(has_corner(f[0], 11, 9.5));
  // The same as floor_footprint's four corners there.
  std::array<Eigen::Vector2d, 4> corners;
  REQUIRE(floor_footprint(pinhole_down(), level_at(10, 7.5, 2), corners));
  CHECK(overlap_area(f[0].polygon, std::vector<Eigen::Vector2d>(corners.begin(), corners.end())) == Approx(8.0));
}

TEST_CASE("a picture 0.5 m from the south wall, 2 m up, lands on the floor and as a trapezoid on the wall",
          "[catalog][footprint][walls]") {
  // Camera at (0.5, 7.5, 2). On the floor the rays reach x = 0.5 - 1 = -0.5: the wall (x = 0) cuts it at x = 0.
  // On the wall a point (0, y, z) is 0.5 m in front of the camera along W's x and 2 - z below it: image y is
  // 0.5 / (2 - z) <= 0.5, so z <= 1; image x is |y - 7.5| / (2 - z) <= 1. The trapezoid (y, z):
  // (5.5, 0) (9.5, 0) (8.5, 1) (6.5, 1), area (4 + 2) / 2 = 3 m^2.
  const auto f = hold_footprints(pinhole_down(), level_at(0.5, 7.5, 2), HoldBox{});
  REQUIRE(f.size() == 2);
  const SurfaceFootprint* floor = on(f, Surface::floor);
  const SurfaceFootprint* wall = on(f, Surface::south);
  REQUIRE(floor != nullptr);
  REQUIRE(wall != nullptr);
  CHECK(floor->area == Approx(1.5 * 4.0));
  CHECK(has_corner(*floor, 0, 5.5));
  CHECK(has_corner(*floor, 1.5, 9.5));
  CHECK(wall->polygon.size() == 4);
  CHECK(wall->area == Approx(3.0));
  CHECK(has_corner(*wall, 5.5, 0));
  CHECK(has_corner(*wall, 9.5, 0));
  CHECK(has_corner(*wall, 8.5, 1));
  CHECK(has_corner(*wall, 6.5, 1));
  // Counter-clockwise in the wall's (y, z).
  double twice = 0;
  for (std::size_t i = 0; i < wall->polygon.size(); ++i) {
    const auto& a = wall->polygon[i];
    const auto& b = wall->polygon[(i + 1) % wall->polygon.size()];
    twice += a.x() * b.y() - b.x() * a.y();
  }
  CHECK(twice > 0);
}

TEST_CASE("a point of a wall is covered inside the trapezoid and not outside it", "[catalog][footprint][walls]") {
  const DownCamera cam = pinhole_down();
  const HoldBox hold;
  const auto T = level_at(0.5, 7.5, 2);
  CHECK(sees_surface_point(cam, T, hold, Surface::south, {7.5, 0.5}));
  CHECK(sees_surface_point(cam, T, hold, Surface::south, {8.7, 0.7}));   // |dy| 1.2 <= 2 - 0.7
  CHECK_FALSE(sees_surface_point(cam, T, hold, Surface::south, {8.9, 0.7}));  // 1.4 > 1.3
  CHECK_FALSE(sees_surface_point(cam, T, hold, Surface::south, {7.5, 1.1}));  // above z = 1
  CHECK(sees_surface_point(cam, T, hold, Surface::floor, {0.2, 7.5}));
  CHECK_FALSE(sees_surface_point(cam, T, hold, Surface::floor, {1.6, 7.5}));
  // The other walls are out of sight, and a point off the face is on no surface.
  CHECK_FALSE(sees_surface_point(cam, T, hold, Surface::north, {7.5, 0.5}));
  CHECK_FALSE(sees_surface_point(cam, T, hold, Surface::south, {15.5, 0.5}));
  // A camera outside the hold (a bad pose) sees nothing of it.
  CHECK_FALSE(sees_surface_point(cam, level_at(-0.1, 7.5, 2), hold, Surface::floor, {0.2, 7.5}));
  CHECK(hold_footprints(cam, level_at(-0.1, 7.5, 2), hold).empty());
}

TEST_CASE("a picture in a corner lands on the floor and both walls, and turns with the yaw",
          "[catalog][footprint][walls]") {
  // At (0.5, 0.5, 2), yaw 0. The east wall (y = 0): a point (x, 0, z) is imaged at image x 0.5 / (2 - z) <= 1,
  // so z <= 1.5, and image y (0.5 - x) / (2 - z), so |x - 0.5| <= (2 - z) / 2, and x >= 0 (the south wall):
  // (0, 0) (1.5, 0) (0.75, 1.5) (0.25, 1.5) (0, 1); area the integral of (2 - z) over [0, 1.5] less the
  // triangle beyond x = 0, 1.875 - 0.25. The south wall (x = 0): z <= 1, |y - 0.5| <= 2 - z, y >= 0:
  // (0, 0) (2.5, 0) (1.5, 1) (0, 1), area 2. The floor: x in [0, 1.5], y in [0, 2.5].
  const auto f = hold_footprints(pinhole_down(), level_at(0.5, 0.5, 2), HoldBox{});
  REQUIRE(f.size() == 3);
  const SurfaceFootprint* east = on(f, Surface::east);
  const SurfaceFootprint* south = on(f, Surface::south);
  REQUIRE(east != nullptr);
  REQUIRE(south != nullptr);
  REQUIRE(on(f, Surface::floor) != nullptr);
  CHECK(east->polygon.size() == 5);
  CHECK(has_corner(*east, 0, 0));
  CHECK(has_corner(*east, 1.5, 0));
  CHECK(has_corner(*east, 0.75, 1.5));
  CHECK(has_corner(*east, 0.25, 1.5));
  CHECK(has_corner(*east, 0, 1));
  CHECK(east->area == Approx(1.625));
  CHECK(south->polygon.size() == 4);
  CHECK(has_corner(*south, 0, 0));
  CHECK(has_corner(*south, 2.5, 0));
  CHECK(has_corner(*south, 1.5, 1));
  CHECK(has_corner(*south, 0, 1));
  CHECK(south->area == Approx(2.0));
  CHECK(on(f, Surface::floor)->area == Approx(1.5 * 2.5));
  // Yaw 90 deg: image x (the right) is W's +x, image y (the back) W's -y: the two walls swap their shapes.
  const auto g = hold_footprints(pinhole_down(), level_at(0.5, 0.5, 2, M_PI / 2), HoldBox{});
  REQUIRE(on(g, Surface::east) != nullptr);
  CHECK(on(g, Surface::east)->area == Approx(2.0));
  REQUIRE(on(g, Surface::south) != nullptr);
  CHECK(on(g, Surface::south)->area == Approx(1.625));
}

TEST_CASE("the Pelican's distorted camera gives the floor footprint floor_footprint gives, clipped at the walls",
          "[catalog][footprint][walls]") {
  // Its calibration (pelican.yaml); the polygon is the corners' quadrilateral either way.
  DownCamera cam = pinhole_down();
  cam.model.width = 752;
  cam.model.height = 480;
  cam.model.fu = 458.654;
  cam.model.fv = 457.296;
  cam.model.cu = 367.215;
  cam.model.cv = 248.375;
  cam.model.k1 = -0.28340811;
  cam.model.k2 = 0.07395907;
  cam.model.p1 = 0.00019359;
  cam.model.p2 = 1.76187114e-05;
  cam.T_BS.translation() = Eigen::Vector3d(0.06, -0.03, -0.08);
  CaptureRecord r;
  r.position = Eigen::Vector3d(6, 5, 2.5);
  r.roll = 0.05;
  r.pitch = -0.04;
  r.yaw = 0.7;
  const auto T = body_pose(r);
  const auto f = hold_footprints(cam, T, HoldBox{});
  REQUIRE(f.size() == 1);
  std::array<Eigen::Vector2d, 4> corners;
  REQUIRE(floor_footprint(cam, T, corners));
  CHECK(f[0].area == Approx(polygon_area(corners)).epsilon(1e-9));
  // 1 m from the north wall (x = 20) at 4 m: the wall is seen, and the floor part stops at it.
  r.position = Eigen::Vector3d(19.0, 5, 4.0);
  r.yaw = 0.0;
  const auto near_wall = hold_footprints(cam, body_pose(r), HoldBox{});
  const SurfaceFootprint* floor = on(near_wall, Surface::floor);
  const SurfaceFootprint* north = on(near_wall, Surface::north);
  REQUIRE(floor != nullptr);
  REQUIRE(north != nullptr);
  for (const auto& p : floor->polygon) CHECK(p.x() <= 20.0 + 1e-9);
  for (const auto& p : north->polygon) {
    CHECK(p.y() >= 0.0 - 1e-9);  // its (y, z) on the wall's face
    CHECK(p.y() <= 4.0);         // never above the camera: it looks down
  }
  // Its middle is imaged; 5 cm beyond any corner is not (the lens bows the picture's edges inward between
  // the corner rays, so the polygon may claim a little more than the picture holds, never less).
  Eigen::Vector2d middle = Eigen::Vector2d::Zero();
  for (const auto& p : north->polygon) middle += p / static_cast<double>(north->polygon.size());
  CHECK(sees_surface_point(cam, body_pose(r), HoldBox{}, Surface::north, middle));
  for (const auto& p : north->polygon) {
    CHECK_FALSE(sees_surface_point(cam, body_pose(r), HoldBox{}, Surface::north, p + 0.05 * (p - middle).normalized()));
  }
}

TEST_CASE("surfaces have names and coordinates a surveyor can give", "[catalog][footprint][walls]") {
  for (const Surface s : kSurfaces) {
    REQUIRE(surface_from_name(surface_name(s)) == s);
  }
  CHECK_FALSE(surface_from_name("port").has_value());
  const HoldBox hold;
  CHECK(surface_point(hold, Surface::north, {7.5, 3.0}).isApprox(Eigen::Vector3d(20, 7.5, 3)));
  CHECK(surface_point(hold, Surface::west, {4.0, 2.0}).isApprox(Eigen::Vector3d(4, 15, 2)));
  CHECK(surface_point(hold, Surface::east, {4.0, 2.0}).isApprox(Eigen::Vector3d(4, 0, 2)));
  CHECK(surface_coordinates(Surface::south, Eigen::Vector3d(0, 3, 1)).isApprox(Eigen::Vector2d(3, 1)));
  CHECK(on_surface(hold, Surface::north, {15.0, 12.0}));
  CHECK_FALSE(on_surface(hold, Surface::north, {15.1, 1.0}));
  CHECK_FALSE(on_surface(hold, Surface::east, {1.0, -0.1}));
  CHECK(std::string(first_axis(Surface::north)) == "y");
  CHECK(std::string(first_axis(Surface::east)) == "x");
}

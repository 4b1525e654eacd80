// The catalog's queries: a mission's images, images near a pose, images
// whose floor footprint covers a point.
#include <catch2/catch.hpp>

#include "payload/catalog/image_catalog.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"

using namespace payload::catalog;
using catalog_test::make_pixels;
using catalog_test::ScratchFolder;

namespace {

CaptureRecord posed(double x, double y, double z, const char* mission, int item) {
  CaptureRecord r = catalog_test::make_record(item, mission);
  r.position = Eigen::Vector3d(x, y, z);
  r.roll = r.pitch = r.yaw = 0.0;
  return r;
}

std::vector<std::int64_t> ids(const std::vector<CatalogEntry>& rows) {
  std::vector<std::int64_t> v;
  for (const auto& e : rows) v.push_back(e.id);
  return v;
}

// Five captures of two missions (ids 1..5).
std::unique_ptr<ImageCatalog> survey(const std::string& dir) {
  auto cat = ImageCatalog::open(dir, OpenMode::write);
  REQUIRE(cat.ok());
  const auto px = make_pixels(16, 12, 1);
  const GreyImageView img{px.data(), 16, 12, 16};
  REQUIRE((*cat)->store(posed(2, 2, 2, "hold_survey", 0), img).ok());     // 1
  REQUIRE((*cat)->store(posed(6, 2, 2, "hold_survey", 1), img).ok());     // 2
  REQUIRE((*cat)->store(posed(10, 8, 3, "bulkhead", 0), img).ok());       // 3
  REQUIRE((*cat)->store(posed(6.5, 2.2, 2, "hold_survey", 2), img).ok()); // 4
  REQUIRE((*cat)->store(posed(13.5, 8, 3, "bulkhead", 1), img).ok());       // 5
  return std::move(cat).value();
}

DownCamera pinhole_down() {
  DownCamera c;
  c.model.fu = c.model.fv = 400.0;
  c.model.cu = 319.5;
  c.model.cv = 239.5;
  c.model.width = 640;
  c.model.height = 480;
  Eigen::Matrix3d R;
  R << 0, -1, 0, -1, 0, 0, 0, 0, -1;
  c.T_BS.linear() = R;
  return c;
}

}  // namespace

TEST_CASE("list gives a mission's images in the order they were taken, or every image", "[catalog][query]") {
  ScratchFolder dir;
  auto cat = survey(dir.str());
  CHECK(ids(*cat->list("hold_survey")) == std::vector<std::int64_t>{1, 2, 4});
  CHECK(ids(*cat->list("bulkhead")) == std::vector<std::int64_t>{3, 5});
  CHECK(cat->list("no_such_mission")->empty());
  CHECK(ids(*cat->list()) == std::vector<std::int64_t>{1, 2, 3, 4, 5});
}

TEST_CASE("near gives the images within the radius of a point, nearest first, with their distance",
          "[catalog][query]") {
  ScratchFolder dir;
  auto cat = survey(dir.str());
  const auto rows = cat->near(Eigen::Vector3d(6.4, 2.0, 2.0), 1.0);
  REQUIRE(rows.ok());
  CHECK(ids(*rows) == std::vector<std::int64_t>{4, 2});  // 0.22 m and 0.4 m
  CHECK((*rows)[0].distance == Approx(std::hypot(0.1, 0.2)));
  CHECK((*rows)[1].distance == Approx(0.4));
  // The box prefilter is not the answer: (10, 8, 3) is inside the box of radius 4.5 around (6.5, 5, 2) but 4.72 m away.
  CHECK(ids(*cat->near(Eigen::Vector3d(6.5, 5.0, 2.0), 4.5)) == std::vector<std::int64_t>{4, 2});
  CHECK(cat->near(Eigen::Vector3d(0, 0, 0), 0.5)->empty());
  CHECK_FALSE(cat->near(Eigen::Vector3d(0, 0, 0), -1.0).ok());
}

TEST_CASE("covering gives the images whose footprint holds the floor point", "[catalog][query]") {
  ScratchFolder dir;
  auto cat = survey(dir.str());
  const DownCamera cam = pinhole_down();
  // At 2 m the picture spans +-1.6 m across the body (W y at yaw 0) and +-1.2 m along it (W x).
  CHECK(ids(*cat->covering(Eigen::Vector2d(6.2, 2.1), cam)) == std::vector<std::int64_t>{2, 4});
  CHECK(ids(*cat->covering(Eigen::Vector2d(3.1, 3.5), cam)) == std::vector<std::int64_t>{1});   // 1.1 along, 1.5 across
  CHECK(cat->covering(Eigen::Vector2d(3.3, 2.0), cam)->empty());                               // 1.3 along: outside
  // At 3 m: +-1.8 m along x.
  CHECK(ids(*cat->covering(Eigen::Vector2d(11.5, 8.0), cam)) == std::vector<std::int64_t>{3});
  CHECK(ids(*cat->covering(Eigen::Vector2d(11.75, 8.0), cam)) == std::vector<std::int64_t>{3, 5});
  DownCamera bad = cam;
  bad.model.fu = 0.0;
  CHECK_FALSE(cat->covering(Eigen::Vector2d(6.2, 2.1), bad).ok());
}

TEST_CASE("covering a point of a wall gives the images that hold it, from the pose, the calibration and the hold",
          "[catalog][query][walls]") {
  ScratchFolder dir;
  auto opened = ImageCatalog::open(dir.str(), OpenMode::write);
  REQUIRE(opened.ok());
  auto& cat = *opened;
  const auto px = make_pixels(16, 12, 1);
  const GreyImageView img{px.data(), 16, 12, 16};
  REQUIRE(cat->store(posed(0.5, 7.5, 2, "wall", 0), img).ok());   // 1: 0.5 m from the south wall
  REQUIRE(cat->store(posed(0.6, 7.6, 2, "wall", 1), img).ok());   // 2: beside it
  REQUIRE(cat->store(posed(10, 7.5, 2, "middle", 0), img).ok());  // 3: sees the floor only
  const DownCamera cam = pinhole_down();
  const HoldBox hold;  // 20 x 15 x 12 m
  // The picture spans tan 0.6 along W x: the south wall (x = 0) is seen from d m away up to z = 2 - d / 0.6
  // (1.17 m for image 1, 1.0 m for image 2), and +-0.8 (2 - z) along it.
  CHECK(ids(*cat->covering(Surface::south, Eigen::Vector2d(7.5, 0.5), cam, hold)) == std::vector<std::int64_t>{1, 2});
  CHECK(ids(*cat->covering(Surface::south, Eigen::Vector2d(7.5, 1.1), cam, hold)) == std::vector<std::int64_t>{1});
  CHECK(cat->covering(Surface::south, Eigen::Vector2d(7.5, 1.3), cam, hold)->empty());
  CHECK(ids(*cat->covering(Surface::south, Eigen::Vector2d(8.7, 0.4), cam, hold)) == std::vector<std::int64_t>{1, 2});
  CHECK(ids(*cat->covering(Surface::south, Eigen::Vector2d(6.3, 0.4), cam, hold)) == std::vector<std::int64_t>{1});
  CHECK(cat->covering(Surface::north, Eigen::Vector2d(7.5, 0.5), cam, hold)->empty());
  CHECK(ids(*cat->covering(Surface::floor, Eigen::Vector2d(10.5, 7.0), cam, hold)) == std::vector<std::int64_t>{3});
  // A point off the wall's face is refused, saying where the face is.
  const auto off = cat->covering(Surface::south, Eigen::Vector2d(16.0, 1.0), cam, hold);
  REQUIRE_FALSE(off.ok());
  CHECK(off.error().message().find("y must be within [0, 15]") != std::string::npos);
  HoldBox empty;
  empty.max = empty.min;
  CHECK_FALSE(cat->covering(Surface::south, Eigen::Vector2d(7.5, 0.5), cam, empty).ok());
}

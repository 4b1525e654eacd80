// The return to a captured image over MAVLink (MAV_CMD_USER_1): a signed
// command with the catalog's image id (and a stand-off) loads the mission
// mav-catalog revisit writes, validated like an upload, or is denied with
// the reason. The catalog is a real one in a temporary folder.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <optional>
#include <cstring>
#include <string>

#include "firmware/ground_link/catalog_revisits.hpp"
#include "firmware/ground_link/ground_link.hpp"
#include "firmware/tools/revisit.hpp"
#include "firmware/vehicle_description.hpp"
#include "payload/catalog/image_catalog.hpp"
#include "tests/firmware/ground_link/link_rig.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"

using namespace firmware;
using namespace test_ground_link;
namespace cat = payload::catalog;

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

cat::DownCamera builtin_camera() {
  const auto& cal = builtin_vehicle().camera.calibration;
  cat::DownCamera c;
  c.model = cal;
  c.T_BS = cal.T_BS;
  return c;
}

// Three captures: 1 at (4, 3, 2) yaw 0.3, 2 at (0.5, 3, 2) (outside the
// default fence's clearance: x below 1.3 m), 3 at (6, 5, 2.5).
void make_catalog(const std::string& dir) {
  auto c = cat::ImageCatalog::open(dir, cat::OpenMode::write);
  REQUIRE(c.ok());
  const auto px = catalog_test::make_pixels(32, 24, 1);
  const Eigen::Vector3d at[] = {{4.0, 3.0, 2.0}, {0.5, 3.0, 2.0}, {6.0, 5.0, 2.5}};
  for (int i = 0; i < 3; ++i) {
    cat::CaptureRecord r = catalog_test::make_record(i + 1);
    r.position = at[i];
    r.roll = r.pitch = 0.0;
    r.yaw = i == 0 ? 0.3 : 0.0;
    REQUIRE((*c)->store(r, cat::GreyImageView{px.data(), 32, 24, 32}).ok());
  }
}

ml::CommandLong revisit(float id, float standoff = kNaN) {
  ml::CommandLong c;
  c.command = mav::kCmdRevisitImage;
  c.param1 = id;
  c.param2 = standoff;
  c.target_system = 1;
  c.target_component = 1;
  return c;
}

std::string text_of(const ml::Statustext& s) { return std::string(s.text.data(), strnlen(s.text.data(), s.text.size())); }

std::string all_texts(const Gcs& g) {
  std::string t;
  // Chunks of one long text (one id) joined again: the last is shorter than 50.
  for (const auto& s : g.all<ml::Statustext>()) {
    const std::string part = text_of(s);
    t += part;
    if (s.id == 0 || part.size() < 50) t += "|";
  }
  return t;
}

struct RevisitRig {
  RevisitRig() {
    make_catalog(dir.str());
    auto p = CatalogRevisits::open(dir.str(), builtin_camera());
    REQUIRE(p.ok());
    planner.emplace(std::move(p.value()));
    r.link.set_revisit_planner(&*planner);
  }
  catalog_test::ScratchFolder dir;
  Rig r;
  std::optional<CatalogRevisits> planner;
};

}  // namespace

TEST_CASE("a signed revisit of a catalog image loads the mission mav-catalog revisit builds and is accepted") {
  RevisitRig t;
  CHECK(t.planner->images() == 3);
  t.r.gcs.send(revisit(1), true);
  t.r.step();
  t.r.step();  // the hand-over's answer
  REQUIRE(t.r.sink.adopted.size() == 1);
  const control::Mission& m = t.r.sink.adopted[0];
  REQUIRE(m.waypoints.size() == 1);
  CHECK(m.waypoints[0].x == Approx(4.0));
  CHECK(m.waypoints[0].y == Approx(3.0));
  CHECK(m.waypoints[0].z == Approx(2.0));
  CHECK(m.waypoints[0].yaw == Approx(0.3));
  CHECK(m.waypoints[0].capture);
  CHECK(m.land);
  CHECK(m.takeoff_height == Approx(2.0));
  // The same as the workstation's mav-catalog revisit (firmware/tools/revisit.hpp).
  auto rows = (*cat::ImageCatalog::open(t.dir.str(), cat::OpenMode::read_only))->list();
  REQUIRE(rows.ok());
  const auto expected = tools::revisit_mission(rows.value()[0], builtin_camera(), {});
  REQUIRE(expected.ok());
  CHECK(m.waypoints[0].x == expected.value().waypoints[0].x);
  CHECK(m.waypoints[0].hold_s == expected.value().waypoints[0].hold_s);
  CHECK(m.speed == expected.value().speed);
  const auto acks = t.r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].command == mav::kCmdRevisitImage);
  CHECK(acks[0].result == mav::kResultAccepted);
  CHECK(all_texts(t.r.gcs).find("revisit of image 1 loaded") != std::string::npos);
  // A download now returns it: take-off, speed, the waypoint, its capture, the landing.
  CHECK(t.r.link.mission_items() == 5);
  CHECK(t.r.link.mission_item(2).command == mav::kCmdNavWaypoint);
  CHECK(t.r.link.mission_item(3).command == mav::kCmdImageStartCapture);
  CHECK(t.r.link.counters().revisits_accepted == 1);
}

TEST_CASE("a revisit with a stand-off keeps the picture's centre on the floor at the camera height asked") {
  RevisitRig t;
  t.r.gcs.send(revisit(3, 1.0f), true);
  t.r.step();
  t.r.step();
  REQUIRE(t.r.sink.adopted.size() == 1);
  const control::Waypoint& w = t.r.sink.adopted[0].waypoints[0];
  cat::CaptureRecord old_pose, new_pose;
  old_pose.position = Eigen::Vector3d(6.0, 5.0, 2.5);
  new_pose.position = Eigen::Vector3d(w.x, w.y, w.z);
  new_pose.yaw = w.yaw;
  Eigen::Vector2d a, b;
  REQUIRE(cat::centre_floor_point(builtin_camera(), cat::body_pose(old_pose), a));
  REQUIRE(cat::centre_floor_point(builtin_camera(), cat::body_pose(new_pose), b));
  CHECK((a - b).norm() < 1e-6);
  const double camera_z = (cat::body_pose(new_pose) * builtin_camera().T_BS).translation().z();
  CHECK(camera_z == Approx(1.0));
  CHECK(t.r.gcs.all<ml::CommandAck>().at(0).result == mav::kResultAccepted);
}

TEST_CASE("a revisit is denied with its reason: unknown image, no catalog, validation naming the field, a bad stand-off") {
  RevisitRig t;
  t.r.gcs.send(revisit(42), true);
  t.r.step();
  t.r.gcs.send(revisit(2), true);  // outside the fence's clearance
  t.r.step();
  t.r.gcs.send(revisit(1, -1.0f), true);
  t.r.step();
  t.r.gcs.send(revisit(1.5f), true);  // not an id
  t.r.step();
  CHECK(t.r.sink.adopted.empty());
  const auto acks = t.r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 4);
  for (const auto& a : acks) CHECK(a.result == mav::kResultDenied);
  CHECK(acks[0].result_param2 == static_cast<std::int32_t>(CommandDenial::unknown_image));
  CHECK(acks[1].result_param2 == static_cast<std::int32_t>(CommandDenial::mission_refused));
  CHECK(acks[2].result_param2 == static_cast<std::int32_t>(CommandDenial::mission_refused));
  CHECK(acks[3].result_param2 == static_cast<std::int32_t>(CommandDenial::invalid));
  const std::string texts = all_texts(t.r.gcs);
  INFO(texts);
  CHECK(texts.find("revisit denied: no image 42 in the catalog") != std::string::npos);
  CHECK(texts.find("revisit 2 refused: waypoint 0") != std::string::npos);
  CHECK(texts.find("field 'x'") != std::string::npos);
  CHECK(texts.find("revisit 1 refused: the stand-off must be a height > 0 m") != std::string::npos);
  CHECK(texts.find("param1 must be an image id") != std::string::npos);
  CHECK(t.r.link.counters().revisits_denied == 4);

  Rig none;  // no planner: the image runs without --catalog
  none.gcs.send(revisit(1), true);
  none.step();
  const auto a = none.gcs.all<ml::CommandAck>();
  REQUIRE(a.size() == 1);
  CHECK(a[0].result == mav::kResultDenied);
  CHECK(a[0].result_param2 == static_cast<std::int32_t>(CommandDenial::no_catalog));
  CHECK(all_texts(none.gcs).find("revisit denied: no catalog") != std::string::npos);
}

TEST_CASE("an unsigned revisit is denied before the catalog is looked at, and an armed flight refuses the mission") {
  RevisitRig t;
  t.r.gcs.send(revisit(1), false);
  t.r.step();
  CHECK(t.r.link.counters().revisits == 0);
  CHECK(t.r.link.counters().commands_unsigned == 1);
  REQUIRE(t.r.gcs.all<ml::CommandAck>().size() == 1);
  CHECK(t.r.gcs.all<ml::CommandAck>()[0].result_param2 == static_cast<std::int32_t>(CommandDenial::not_signed));

  t.r.sink.flying = true;
  t.r.gcs.send(revisit(1), true);
  t.r.step();
  t.r.step();
  const auto acks = t.r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 2);
  CHECK(acks[1].result == mav::kResultTemporarilyRejected);
  CHECK(acks[1].result_param2 == static_cast<std::int32_t>(CommandDenial::not_now));
  CHECK(all_texts(t.r.gcs).find("revisit of image 1 refused: the flight is armed") != std::string::npos);
}

TEST_CASE("a capture stored in flight can be revisited at once, and a full table counts what it drops") {
  RevisitRig t;
  cat::CaptureRecord r = catalog_test::make_record(9);
  r.position = Eigen::Vector3d(8.0, 7.0, 3.0);
  r.roll = r.pitch = r.yaw = 0.0;
  REQUIRE(t.planner->add(17, r));
  t.r.gcs.send(revisit(17), true);
  t.r.step();
  t.r.step();
  REQUIRE(t.r.sink.adopted.size() == 1);
  CHECK(t.r.sink.adopted[0].waypoints[0].x == Approx(8.0));

  catalog_test::ScratchFolder small;
  make_catalog(small.str());
  auto p = CatalogRevisits::open(small.str(), builtin_camera(), {}, 1);
  REQUIRE(p.ok());
  CHECK(p.value().add(20, r));
  CHECK_FALSE(p.value().add(21, r));
  CHECK(p.value().dropped() == 1);
  // A folder without a catalog cannot be opened read-only: the image says so at start-up.
  CHECK_FALSE(CatalogRevisits::open("/nonexistent/mav_catalog", builtin_camera()).ok());
}

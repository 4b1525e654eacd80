// The capture path: a request from the control loop, the estimation loop's
// poses and the camera's next frame become one pose-tagged row of the
// catalog, the pose taken at the frame's exposure time; what cannot be
// captured is counted; and none of the loops' calls touches the heap.
#include <catch2/catch.hpp>

#include <vector>

#include "firmware/capture_link.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"
#include "tests/support/allocation_counter.hpp"

namespace ef = estimation::fusion;
namespace cat = payload::catalog;

namespace {

constexpr hal::TimeNs kMs = hal::kNsPerMs;

ef::FusedEstimate estimate_at(hal::TimeNs t) {
  // The vehicle flies along x at 1 m/s; yaw turns at 0.5 rad/s.
  ef::FusedEstimate e;
  e.t = t;
  const double s = hal::to_seconds(t);
  e.position = Eigen::Vector3d(s, 2.0, 1.5);
  e.roll = 0.01;
  e.pitch = -0.02;
  e.yaw = 0.5 * s;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) e.covariance(i, j) = 10.0 * i + j;  // each element tells where it came from
  }
  e.position_valid = true;
  e.sources[static_cast<std::size_t>(ef::Source::laser)].active = true;
  e.sources[static_cast<std::size_t>(ef::Source::tracker)].active = true;
  return e;
}

struct Frame {
  std::vector<std::uint8_t> pixels;
  drivers::ueye::FrameView view;
  Frame(hal::TimeNs t, std::uint32_t sequence, std::uint32_t w = 64, std::uint32_t h = 48) {
    pixels = catalog_test::make_pixels(w, h, sequence);
    view.data = pixels.data();
    view.width = w;
    view.height = h;
    view.stride = w;
    view.time = t;
    view.sequence = sequence;
    view.exposure = 4 * kMs;
    view.gain = 7;
  }
};

firmware::CaptureLinkConfig config(const catalog_test::ScratchFolder& dir) {
  firmware::CaptureLinkConfig c;
  c.folder = dir.str();
  c.mission = "hold_survey";
  c.wall_clock = false;
  c.worker.max_width = 64;
  c.worker.max_height = 48;
  c.catalog.reserve_bytes = 0;
  return c;
}

}  // namespace

TEST_CASE("capture link: the first frame after a request, tagged with the pose at its exposure time",
          "[capture]") {
  catalog_test::ScratchFolder dir;
  auto link = firmware::CaptureLink::open(config(dir));
  REQUIRE(link.ok());
  firmware::CaptureLink& k = **link;
  k.start();
  for (hal::TimeNs t = 0; t <= 1000 * kMs; t += 10 * kMs) {
    k.on_estimate(estimate_at(t));
    k.poll(t);  // the camera thread takes them as they come
  }
  k.on_control(900 * kMs, 1, 3);  // the executive's count went 0 -> 1 at waypoint 3
  k.on_control(905 * kMs, 1, 3);  // the same request: not a new one
  const Frame before(895 * kMs, 41);
  const Frame after(953 * kMs, 42);
  const Frame later(1003 * kMs, 43);
  CHECK(k.on_frame(before.view, 960 * kMs));  // exposed before the request: not it
  CHECK(k.on_frame(after.view, 960 * kMs));
  CHECK(k.on_frame(later.view, 1010 * kMs));  // no request left
  k.stop();

  const firmware::CaptureLinkCounters c = k.counters();
  CHECK(c.requests == 1);
  CHECK(c.tagged == 1);
  CHECK(c.worker.stored == 1);
  auto rows = k.catalog().list();
  REQUIRE(rows.ok());
  REQUIRE(rows->size() == 1);
  const cat::CatalogEntry& e = rows->front();
  CHECK(e.record.t == 953 * kMs);
  CHECK(e.record.sequence == 42);
  CHECK(e.record.position.x() == Approx(0.953));  // between the 950 and 960 ms estimates
  CHECK(e.record.yaw == Approx(0.4765));
  CHECK(e.record.roll == Approx(0.01));
  CHECK(e.record.item == 3);
  CHECK(e.record.mission.view() == "hold_survey");
  CHECK(e.record.camera.view() == "down");
  CHECK(e.record.exposure_ns == 4 * kMs);
  CHECK(e.record.gain == 7);
  CHECK(e.record.sources.view() == "laser,tracker");
  CHECK(e.record.position_valid);
  CHECK(e.record.wall_ns == 0);
  // (x, y, z, yaw) = the fusion's rows and columns 0, 1, 2, 6.
  CHECK(e.record.covariance(0, 3) == Approx(6.0));
  CHECK(e.record.covariance(3, 3) == Approx(66.0));
  CHECK(e.record.covariance(1, 2) == Approx(12.0));
  CHECK(k.catalog().check(e).ok);
}

TEST_CASE("capture link: a frame waits for its pose, no frame or no pose is counted, not waited for", "[capture]") {
  catalog_test::ScratchFolder dir;
  auto link = firmware::CaptureLink::open(config(dir));
  REQUIRE(link.ok());
  firmware::CaptureLink& k = **link;
  for (hal::TimeNs t = 0; t <= 100 * kMs; t += 10 * kMs) k.on_estimate(estimate_at(t));

  // The frame is newer than the newest pose: offered again until the pose comes.
  k.on_control(100 * kMs, 1, 0);
  const Frame f(104 * kMs, 1);
  CHECK_FALSE(k.on_frame(f.view, 105 * kMs));
  k.on_estimate(estimate_at(110 * kMs));
  CHECK(k.on_frame(f.view, 111 * kMs));
  CHECK(k.counters().tagged == 1);

  // No frame for longer than frame_timeout: given up, and the next request is served.
  k.on_control(200 * kMs, 2, 1);
  k.poll(200 * kMs + k.config().frame_timeout + 1);
  CHECK(k.counters().no_frame == 1);

  // A pose that never comes: the frame waits pose_wait, then no-pose.
  k.on_control(1500 * kMs, 3, 2);
  const Frame g(1500 * kMs, 2);
  CHECK_FALSE(k.on_frame(g.view, 1510 * kMs));
  CHECK(k.on_frame(g.view, 1500 * kMs + k.config().pose_wait + 1));
  CHECK(k.counters().no_pose == 1);
  CHECK(k.counters().tagged == 1);

  // A frame older than every pose kept.
  for (hal::TimeNs t = 2000 * kMs; t <= 3000 * kMs; t += 10 * kMs) {
    k.on_estimate(estimate_at(t));
    k.poll(t);
  }
  k.on_control(2300 * kMs, 4, 3);
  const Frame old(2301 * kMs, 3);  // 0.7 s old: the history keeps 0.64 s
  CHECK(k.on_frame(old.view, 3000 * kMs));
  CHECK(k.counters().no_pose == 2);
  k.start();
  k.stop();
  CHECK(k.counters().worker.stored == 1);
}

TEST_CASE("capture link: a new flight's count starts again from zero", "[capture]") {
  catalog_test::ScratchFolder dir;
  auto link = firmware::CaptureLink::open(config(dir));
  REQUIRE(link.ok());
  firmware::CaptureLink& k = **link;
  k.on_control(0, 2, 1);
  k.on_control(10, 0, -1);
  k.on_control(20, 1, 0);
  CHECK(k.counters().requests == 3);
}

TEST_CASE("capture link: a mission name too long for a record is refused at open", "[capture]") {
  catalog_test::ScratchFolder dir;
  firmware::CaptureLinkConfig c = config(dir);
  c.mission = std::string(80, 'm');
  auto link = firmware::CaptureLink::open(c);
  REQUIRE_FALSE(link.ok());
  CHECK(link.error().message().find("mission name") != std::string::npos);
}

TEST_CASE("capture link: the control, estimation and camera sides allocate nothing", "[capture][alloc]") {
  catalog_test::ScratchFolder dir;
  auto link = firmware::CaptureLink::open(config(dir));
  REQUIRE(link.ok());
  firmware::CaptureLink& k = **link;  // the worker is not started: its thread's allocations are not the loops'
  std::vector<ef::FusedEstimate> estimates;
  for (hal::TimeNs t = 0; t <= 2000 * kMs; t += 10 * kMs) estimates.push_back(estimate_at(t));
  std::vector<Frame> frames;
  for (int i = 0; i < 40; ++i) frames.emplace_back(i * 50 * kMs + 3 * kMs, static_cast<std::uint32_t>(i));
  std::size_t next_estimate = 0;
  int offered = 0;
  test_support::AllocationCounter allocations;
  for (int i = 0; i < 40; ++i) {
    const hal::TimeNs now = i * 50 * kMs + 11 * kMs;  // the frame is 8 ms old: the estimate after it is in
    while (next_estimate < estimates.size() && estimates[next_estimate].t <= now) k.on_estimate(estimates[next_estimate++]);
    k.on_control(now, static_cast<std::uint32_t>(i / 4), i);  // a request every fourth frame
    k.poll(now);
    offered += k.on_frame(frames[static_cast<std::size_t>(i)].view, now) ? 1 : 0;
  }
  const std::size_t seen = allocations.count();
  CHECK(seen == 0);
  CHECK(offered == 40);
  // 9 requests; the slots (4) take the first 4, the rest are dropped and counted.
  const firmware::CaptureLinkCounters c = k.counters();
  CHECK(c.requests == 9);
  CHECK(c.tagged == 9);
  CHECK(c.worker.enqueued == 4);
  CHECK(c.worker.dropped_queue_full == 5);
}

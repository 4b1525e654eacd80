// The endpoint over the real UDP backend on 127.0.0.1: it learns the ground
// station from its first datagram and answers there, and its step allocates
// nothing while telemetry, fixes and signed commands flow.
#include <catch2/catch.hpp>

#include <array>
#include <chrono>
#include <thread>

#include "firmware/ground_link/catalog_revisits.hpp"
#include "firmware/ground_link/ground_link.hpp"
#include "firmware/vehicle_description.hpp"
#include "payload/catalog/image_catalog.hpp"
#include "hal/posix/udp/udp_port.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"
#include "tests/firmware/ground_link/alloc_loop.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace firmware;
namespace ml = drivers::mavlink;

namespace {
constexpr std::uint32_t kLoopback = 0x7F000001;

template <class M>
void gcs_send(hal::posix::UdpPort& gcs, const M& m, ml::Signer* signer, std::uint8_t seq) {
  std::array<std::uint8_t, ml::kMaxFrameBytes> buf;
  const std::size_t n = ground_link_alloc::encode_gcs(m, signer, seq, buf.data());
  REQUIRE(gcs.send(buf.data(), n).ok());
}
}  // namespace

TEST_CASE("over udp the endpoint answers the ground station it first heard from, and its step allocates nothing") {
  hal::posix::UdpPort vehicle_port, gcs;
  hal::posix::UdpConfig vc;
  vc.local = {kLoopback, 0};  // no peer configured: learnt
  REQUIRE(vehicle_port.open(vc).ok());
  hal::posix::UdpConfig gc;
  gc.local = {kLoopback, 0};
  gc.peer = {kLoopback, vehicle_port.local_port()};
  REQUIRE(gcs.open(gc).ok());

  const GroundLinkConfig cfg = ground_link_alloc::signed_config();
  ground_link_alloc::CountingSink sink;
  hal::SpscRing<estimation::fusion::TrackerInput> tracker(64);
  GroundLink link(cfg, vehicle_port, sink, &tracker);
  // A catalog of one image at (5, 4, 2) for a revisit in the middle.
  catalog_test::ScratchFolder dir;
  payload::catalog::DownCamera camera;
  camera.model = builtin_vehicle().camera.calibration;
  camera.T_BS = builtin_vehicle().camera.calibration.T_BS;
  {
    auto c = payload::catalog::ImageCatalog::open(dir.str(), payload::catalog::OpenMode::write);
    REQUIRE(c.ok());
    payload::catalog::CaptureRecord r = catalog_test::make_record(1);
    r.position = Eigen::Vector3d(5.0, 4.0, 2.0);
    const auto px = catalog_test::make_pixels(32, 24, 1);
    REQUIRE((*c)->store(r, payload::catalog::GreyImageView{px.data(), 32, 24, 32}).ok());
  }
  auto planner = CatalogRevisits::open(dir.str(), camera);
  REQUIRE(planner.ok());
  link.set_revisit_planner(&planner.value());
  ml::CommandLong revisit;
  revisit.command = mav::kCmdRevisitImage;
  revisit.param1 = 1;
  revisit.param2 = 1.2f;  // a close-up: the stand-off's geometry inside the count too
  revisit.target_system = 1;
  payload::catalog::CaptureRecord later = catalog_test::make_record(2);
  ground_link_alloc::GroundStation gs;
  ml::Signer& signer = gs.signer;
  // Frames decoded from what reached the ground station, a datagram at a time.
  const auto from_vehicle = [&gcs](std::uint8_t* buf, std::size_t capacity) -> std::size_t {
    const auto r = gcs.receive(buf, capacity);
    return r.ok() ? r.bytes : 0;
  };

  ml::Heartbeat hb;
  hb.type = mav::kTypeGcs;
  GroundLinkInputs in = ground_link_alloc::first_inputs();
  std::uint8_t seq = 0;
  gcs_send(gcs, hb, nullptr, seq++);
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  link.step(in);
  CHECK(vehicle_port.peer_learnt());
  CHECK(link.link_alive());
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  gs.drain(from_vehicle, true);
  CHECK(gs.by_id[ml::Heartbeat::kId] == 1);

  ml::CommandLong land;
  land.command = mav::kCmdNavLand;
  land.target_system = 1;
  ml::VisionPositionEstimate fix;
  estimation::fusion::TrackerInput got;
  int fixes = 0;
  // A signed mission upload in the middle (count and items in one burst): take-off, a waypoint, land.
  ml::MissionCount count;
  count.count = 3;
  count.target_system = 1;
  std::array<ml::MissionItemInt, 3> items{};
  items[0].command = mav::kCmdNavTakeoff;
  items[0].z = -1.5f;
  items[1].command = mav::kCmdNavWaypoint;
  items[1].x = 40000;
  items[1].y = -30000;
  items[1].z = -2.0f;
  items[2].command = mav::kCmdNavLand;
  for (std::uint16_t k = 0; k < 3; ++k) {
    items[k].seq = k;
    items[k].frame = 1;
    items[k].target_system = 1;
  }
  // The parameter protocol in the middle too: a list and a signed rate change.
  ml::ParamRequestList list;
  list.target_system = 1;
  ml::ParamSet rate;
  rate.target_system = 1;
  rate.param_id = {'S', 'R', '_', 'E', 'X', 'T', '_', 'S', 'T', 'A', 'T', 'E'};
  rate.param_value = 2.0f;
  rate.param_type = 9;
  test_support::AllocationCounter allocations;
  ground_link_alloc::run_steps(
      link, in, 200,
      [&](int i) {
        if (i % 10 == 0) {
          gcs_send(gcs, land, &signer, seq++);
          fix.usec = static_cast<std::uint64_t>(in.now / 1000);
          gcs_send(gcs, fix, &signer, seq++);  // with a key only signed fixes count
          gcs_send(gcs, hb, nullptr, seq++);
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        if (i == 30) {
          gcs_send(gcs, list, nullptr, seq++);
          gcs_send(gcs, rate, &signer, seq++);
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        if (i == 55) {
          gcs_send(gcs, count, &signer, seq++);
          for (const auto& it : items) gcs_send(gcs, it, &signer, seq++);
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        if (i == 120) {
          gcs_send(gcs, revisit, &signer, seq++);
          std::this_thread::sleep_for(std::chrono::milliseconds(1));
        }
        if (i == 150) planner.value().add(2, later);  // a capture stored in flight
      },
      [&] {
        while (tracker.try_pop(got)) ++fixes;
        gs.drain(from_vehicle, true);
      });
  const std::size_t allocated = allocations.count();
  CHECK(allocated == 0);
  CHECK(sink.n == 20);
  CHECK(fixes == 20);
  CHECK(gs.by_id[ml::CommandAck::kId] == 20 + 1);  // the lands and the revisit
  CHECK(link.counters().revisits_accepted == 1);
  CHECK(planner.value().images() == 2);
  // The upload and the revisit were validated and handed over (and acknowledged) inside the counted steps.
  CHECK(sink.offers == 2);
  CHECK(link.counters().mission_uploads_accepted == 1);
  CHECK(gs.by_id[ml::MissionAck::kId] == 1);
  CHECK(link.mission_items() == 5);  // the revisit's: take-off, speed, waypoint, capture, land
  CHECK(gs.by_id[ml::Attitude::kId] >= 19);
  CHECK(link.counters().param_sets_accepted == 1);
  CHECK(gs.by_id[ml::ParamValue::kId] == 10 + 1);  // the ten rates listed, and the set's answer
  CHECK(link.counters().send_failures == 0);
}

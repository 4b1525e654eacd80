// The mission protocol of the vehicle's MAVLink endpoint (upload, download,
// clear, set current, the reached and current items), the reference point's
// messages and TIMESYNC, against the codec as the ground station.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <string>

#include "firmware/ground_link/ground_link.hpp"
#include "tests/firmware/ground_link/link_rig.hpp"

using namespace firmware;
using namespace test_ground_link;

namespace {

const control::GeoReference kRef{53.5402, 9.9686, 2.0};

// Keyed, with the reference point (kRef) unless told otherwise.
GroundLinkConfig keyed_with(bool reference = true) {
  GroundLinkConfig c = keyed();
  c.have_reference = reference;
  c.reference = kRef;
  return c;
}

ml::MissionItemInt item(std::uint16_t command, std::uint8_t frame, std::int32_t x = 0, std::int32_t y = 0, float z = 0,
                        float p1 = 0, float p4 = 0) {
  ml::MissionItemInt m;
  m.command = command;
  m.frame = frame;
  m.x = x;
  m.y = y;
  m.z = z;
  m.param1 = p1;
  m.param4 = p4;
  m.autocontinue = 1;
  m.target_system = 1;
  m.target_component = 1;
  return m;
}

// A take-off to 1.5 m, two waypoints in MAV_FRAME_LOCAL_NED (x, y in 1e-4 m), a capture after the first, a landing.
std::vector<ml::MissionItemInt> local_mission() {
  return {item(mav::kCmdNavTakeoff, 1, 0, 0, -1.5f),
          item(mav::kCmdNavWaypoint, 1, 40000, -30000, -2.0f, 3.0f, 90.0f),
          item(mav::kCmdImageStartCapture, 2),
          item(mav::kCmdNavWaypoint, 1, 120000, -30000, -3.0f),
          item(mav::kCmdNavLand, 1)};
}

ml::MissionCount count_of(std::size_t n) {
  ml::MissionCount c;
  c.count = static_cast<std::uint16_t>(n);
  c.target_system = 1;
  c.target_component = 1;
  return c;
}

// Runs the ground station's side of an upload: answers each MISSION_REQUEST_INT with its item.
// Returns the MISSION_ACK's result (-1: none within the steps).
int upload(Rig& r, std::vector<ml::MissionItemInt> items, bool sign = true) {
  r.gcs.frames.clear();
  r.gcs.send(count_of(items.size()), sign);
  for (int step = 0; step < 200; ++step) {
    r.step();
    for (const ml::Frame& f : r.gcs.frames) {
      ml::MissionAck a;
      if (ml::decode(f, a)) return a.type;
    }
    const auto requests = r.gcs.all<ml::MissionRequestInt>();
    r.gcs.frames.clear();
    for (const auto& q : requests) {
      REQUIRE(q.seq < items.size());
      ml::MissionItemInt it = items[q.seq];
      it.seq = q.seq;
      r.gcs.send(it, sign);
    }
  }
  return -1;
}

std::string all_text(const Gcs& g) {
  std::string s;
  for (const auto& t : g.all<ml::Statustext>()) s += std::string(t.text.data(), strnlen(t.text.data(), t.text.size()));
  return s;
}

}  // namespace

TEST_CASE("a signed upload is requested item by item, acknowledged once the flight has it, and downloads back") {
  Rig r(keyed_with());
  REQUIRE(upload(r, local_mission()) == mav::kMissionAccepted);
  REQUIRE(r.sink.adopted.size() == 1);
  const control::Mission& m = r.sink.adopted[0];
  CHECK(m.takeoff_height == Approx(1.5));
  REQUIRE(m.waypoints.size() == 2);
  // NED (4, -3, -2) is W (4, 3, 2): the link's to_ned convention.
  CHECK(m.waypoints[0].x == Approx(4.0));
  CHECK(m.waypoints[0].y == Approx(3.0));
  CHECK(m.waypoints[0].z == Approx(2.0));
  CHECK(m.waypoints[0].hold_s == 3.0);
  CHECK(m.waypoints[0].capture);
  CHECK_FALSE(m.waypoints[1].capture);
  CHECK(m.land);
  CHECK(r.link.counters().mission_uploads_accepted == 1);
  CHECK(r.link.mission_items() == 5);

  // The download: MISSION_COUNT, then each item on request, the same as uploaded.
  r.gcs.frames.clear();
  ml::MissionRequestList list;
  list.target_system = 1;
  r.gcs.send(list, false);  // reading needs no signature
  r.step();
  const auto counts = r.gcs.all<ml::MissionCount>();
  REQUIRE(counts.size() == 1);
  CHECK(counts[0].count == 5);
  const auto uploaded = local_mission();
  for (std::uint16_t i = 0; i < 5; ++i) {
    r.gcs.frames.clear();
    ml::MissionRequestInt q;
    q.seq = i;
    q.target_system = 1;
    r.gcs.send(q, false);
    r.step();
    const auto items = r.gcs.all<ml::MissionItemInt>();
    REQUIRE(items.size() == 1);
    CHECK(items[0].seq == i);
    CHECK(items[0].command == uploaded[i].command);
    CHECK(items[0].x == uploaded[i].x);
    CHECK(items[0].z == uploaded[i].z);
    CHECK(items[0].target_system == 255);  // to the ground station that asked
  }
  ml::MissionAck done;
  done.target_system = 1;
  r.gcs.send(done, false);
  r.step();
  CHECK(r.link.counters().mission_downloads == 1);
}

TEST_CASE("items drawn on a map (global frames 0, 3, 10 and their _INT twins) are projected through the reference point") {
  double lat = 0, lon = 0, alt = 0;
  control::geodetic_of(kRef, 4.0, 3.0, 0.0, lat, lon, alt);
  const auto la = static_cast<std::int32_t>(std::lround(lat * 1e7));
  const auto lo = static_cast<std::int32_t>(std::lround(lon * 1e7));
  const std::vector<ml::MissionItemInt> items = {item(mav::kCmdNavTakeoff, 3, la, lo, 1.5f),
                                                 item(mav::kCmdNavWaypoint, 6, la, lo, 2.0f),
                                                 item(mav::kCmdNavWaypoint, 0, la, lo, 2.0f + 2.5f),
                                                 item(mav::kCmdNavWaypoint, 10, la, lo, 3.0f),
                                                 item(mav::kCmdNavLand, 3, la, lo, 0)};
  SECTION("with the reference point") {
    Rig r(keyed_with());
    REQUIRE(upload(r, items) == mav::kMissionAccepted);
    REQUIRE(r.sink.adopted.size() == 1);
    const control::Mission& m = r.sink.adopted[0];
    REQUIRE(m.waypoints.size() == 3);
    for (const auto& w : m.waypoints) {
      CHECK(w.x == Approx(4.0).margin(0.02));  // 1e-7 degree is about 1 cm
      CHECK(w.y == Approx(3.0).margin(0.02));
    }
    CHECK(m.waypoints[0].z == Approx(2.0));  // above home
    CHECK(m.waypoints[1].z == Approx(2.5));  // above sea level, minus the floor's 2 m
    CHECK(m.waypoints[2].z == Approx(3.0));  // above the floor
  }
  SECTION("without one: refused as an unsupported frame, naming the item") {
    Rig r(keyed_with(false));
    CHECK(upload(r, items) == mav::kMissionUnsupportedFrame);
    CHECK(r.sink.adopted.empty());
    CHECK_THAT(all_text(r.gcs), Catch::Matchers::Contains("item 0 (waypoint 0): field 'frame'"));
    CHECK(r.link.counters().mission_uploads_refused == 1);
  }
}

TEST_CASE("an upload the file missions' validation refuses is answered with the item and field, and never handed over") {
  Rig r(keyed_with());
  auto items = local_mission();
  items[3].z = -50.0f;  // 50 m up: through the hold's ceiling
  CHECK(upload(r, items) == mav::kMissionInvalid);
  CHECK(r.sink.adopted.empty());
  const std::string text = all_text(r.gcs);
  INFO(text);
  CHECK_THAT(text, Catch::Matchers::Contains("mission refused: item 3 (waypoint 1): field 'z': 50"));
  // Chunked: one id, chunk_seq 0, 1, ...
  const auto texts = r.gcs.all<ml::Statustext>();
  REQUIRE(texts.size() >= 2);
  CHECK(texts[0].id != 0);
  CHECK(texts[1].id == texts[0].id);
  CHECK(texts[1].chunk_seq == 1);
  CHECK(r.link.mission_items() == 0);  // the vehicle's mission is as it was

  SECTION("an unknown command is unsupported, by name") {
    auto bad = local_mission();
    bad[2].command = 20;  // RETURN_TO_LAUNCH
    CHECK(upload(r, bad) == mav::kMissionUnsupported);
    CHECK_THAT(all_text(r.gcs), Catch::Matchers::Contains("item 2 (waypoint 1): field 'command': unsupported MAV_CMD"));
  }
  SECTION("more items than the storage") {
    r.gcs.frames.clear();
    r.gcs.send(count_of(60000), true);
    r.step();
    const auto acks = r.gcs.all<ml::MissionAck>();
    REQUIRE(acks.size() == 1);
    CHECK(acks[0].type == mav::kMissionNoSpace);
  }
}

TEST_CASE("unsigned, wrongly signed and replayed mission changes are denied and counted, and change nothing") {
  Rig r(keyed_with());
  SECTION("unsigned count") {
    CHECK(upload(r, local_mission(), false) == mav::kMissionDenied);
    CHECK(r.link.counters().mission_unsigned == 1);
    CHECK_THAT(all_text(r.gcs), Catch::Matchers::Contains("mission change denied: unsigned"));
  }
  SECTION("another key") {
    r.gcs.signer.key[0] ^= 0xFF;
    CHECK(upload(r, local_mission()) == mav::kMissionDenied);
    CHECK(r.link.counters().mission_bad_signature == 1);
  }
  SECTION("a replayed count") {
    const auto frame = r.gcs.encode(count_of(0), true);  // an empty upload: it would clear the mission
    r.wire.to_vehicle.push_back(frame);
    r.step();
    r.step();
    CHECK(r.sink.clears == 1);
    r.gcs.frames.clear();
    r.wire.to_vehicle.push_back(frame);
    r.step();
    const auto acks = r.gcs.all<ml::MissionAck>();
    REQUIRE(acks.size() == 1);
    CHECK(acks[0].type == mav::kMissionDenied);
    CHECK(r.link.counters().mission_replayed == 1);
    CHECK(r.sink.clears == 1);
  }
  SECTION("unsigned items inside a signed upload are dropped, and the upload goes on") {
    r.gcs.send(count_of(5), true);
    r.step();
    ml::MissionItemInt forged = item(mav::kCmdNavWaypoint, 1, 0, 0, -30.0f);
    forged.seq = 0;
    r.gcs.send(forged, false);
    r.step();
    CHECK(r.link.counters().mission_unsigned == 1);
    CHECK(r.link.counters().mission_uploads_refused == 0);
  }
  SECTION("an unsigned clear and set-current") {
    ml::MissionClearAll c;
    c.target_system = 1;
    r.gcs.send(c, false);
    ml::MissionSetCurrent s;
    s.target_system = 1;
    s.seq = 1;
    r.gcs.send(s, false);
    r.step();
    r.step();
    CHECK(r.sink.clears == 0);
    CHECK(r.sink.current.empty());
    CHECK(r.link.counters().mission_unsigned == 2);
  }
  CHECK(r.sink.adopted.empty());
}

TEST_CASE("a lost item is asked for again after the timeout and after the retries the upload is cancelled") {
  Rig r(keyed_with());
  r.gcs.send(count_of(5), true);
  r.step();
  CHECK(r.gcs.all<ml::MissionRequestInt>().size() == 1);
  // The ground station stays silent: a request every 1.5 s, 5 times, then the cancel.
  for (int i = 0; i < 1000; ++i) r.step(10 * kMs);
  const auto requests = r.gcs.all<ml::MissionRequestInt>();
  CHECK(requests.size() == 6);
  for (const auto& q : requests) CHECK(q.seq == 0);
  const auto acks = r.gcs.all<ml::MissionAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].type == mav::kMissionOperationCancelled);
  CHECK(r.link.counters().mission_retries == 5);
  CHECK(r.link.counters().mission_timeouts == 1);
  CHECK_THAT(all_text(r.gcs), Catch::Matchers::Contains("timed out waiting for item 0"));
  // And a new upload works afterwards.
  CHECK(upload(r, local_mission()) == mav::kMissionAccepted);
}

TEST_CASE("an item out of sequence is not taken: the one expected is asked for again") {
  Rig r(keyed_with());
  r.gcs.send(count_of(5), true);
  r.step();
  auto items = local_mission();
  items[1].seq = 1;
  r.gcs.frames.clear();
  r.gcs.send(items[1], true);  // item 0 lost on the way
  r.step();
  const auto q = r.gcs.all<ml::MissionRequestInt>();
  REQUIRE(q.size() == 1);
  CHECK(q[0].seq == 0);
  CHECK(r.link.counters().mission_items_out_of_sequence == 1);
}

TEST_CASE("a mission is not changed in flight: the upload and the clear are denied while armed") {
  Rig r(keyed_with());
  r.in.armed = true;
  CHECK(upload(r, local_mission()) == mav::kMissionDenied);
  CHECK_THAT(all_text(r.gcs), Catch::Matchers::Contains("flying"));
  r.in.armed = false;
  SECTION("the flight armed meanwhile: it refuses the hand-over") {
    r.sink.flying = true;
    CHECK(upload(r, local_mission()) == mav::kMissionDenied);
    CHECK(r.link.mission_items() == 0);
  }
  CHECK(r.sink.adopted.empty());
}

TEST_CASE("clear all and set current reach the flight and MISSION_CURRENT and MISSION_ITEM_REACHED use the ground's item numbers") {
  Rig r(keyed_with());
  REQUIRE(upload(r, local_mission()) == mav::kMissionAccepted);
  r.gcs.frames.clear();
  ml::MissionSetCurrent s;
  s.target_system = 1;
  s.seq = 2;  // the capture item: the waypoint after it, waypoint 1 (item 3)
  r.gcs.send(s, true);
  r.step();
  REQUIRE(r.sink.current.size() == 1);
  CHECK(r.sink.current[0] == 1);
  CHECK_FALSE(r.gcs.all<ml::MissionCurrent>().empty());  // answered at once

  r.gcs.frames.clear();
  r.in.armed = true;
  r.in.waypoint = 1;
  r.link.waypoint_reached(0);
  for (int i = 0; i < 110; ++i) r.step();  // over a second: the 1 Hz MISSION_CURRENT
  const auto reached = r.gcs.all<ml::MissionItemReached>();
  REQUIRE(reached.size() == 1);
  CHECK(reached[0].seq == 1);  // waypoint 0 is item 1
  const auto cur = r.gcs.all<ml::MissionCurrent>();
  REQUIRE_FALSE(cur.empty());
  CHECK(cur.back().seq == 3);
  CHECK(cur.back().total == 5);
  CHECK(cur.back().mission_state == mav::kMissionStateActive);

  r.in.armed = false;
  r.gcs.frames.clear();
  ml::MissionClearAll c;
  c.target_system = 1;
  r.gcs.send(c, true);
  r.step();
  r.step();
  CHECK(r.sink.clears == 1);
  const auto acks = r.gcs.all<ml::MissionAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].type == mav::kMissionAccepted);
  CHECK(r.link.mission_items() == 0);
}

TEST_CASE("a file mission given with set_mission downloads as local NED items") {
  Rig r(keyed_with());
  control::Mission m;
  m.takeoff_height = 1.2;
  m.speed = 0.8;
  m.waypoints.push_back({3, 4, 2, 0, 2.5, true});
  m.waypoints.push_back({5, 4, 2.5, 0, 0, false});
  r.link.set_mission(m);
  // take-off, speed, waypoint, capture, waypoint, land
  REQUIRE(r.link.mission_items() == 6);
  CHECK(r.link.mission_item(0).command == mav::kCmdNavTakeoff);
  CHECK(r.link.mission_item(0).z == Approx(-1.2));
  CHECK(r.link.mission_item(1).param2 == Approx(0.8));
  CHECK(r.link.mission_item(2).x == 30000);
  CHECK(r.link.mission_item(2).y == -40000);
  CHECK(r.link.mission_item(2).z == Approx(-2.0));
  CHECK(r.link.mission_item(3).command == mav::kCmdImageStartCapture);
  CHECK(r.link.mission_item(5).command == mav::kCmdNavLand);
  // Round trip: what downloads uploads as the same mission.
  std::vector<ml::MissionItemInt> items;
  for (std::size_t i = 0; i < r.link.mission_items(); ++i) items.push_back(r.link.mission_item(i));
  REQUIRE(upload(r, items) == mav::kMissionAccepted);
  const control::Mission& back = r.sink.adopted.at(0);
  REQUIRE(back.waypoints.size() == 2);
  CHECK(back.waypoints[0].x == Approx(3));
  CHECK(back.waypoints[0].y == Approx(4));
  CHECK(back.waypoints[0].capture);
  CHECK(back.speed == Approx(0.8));
}

TEST_CASE("GPS_GLOBAL_ORIGIN and HOME_POSITION carry the reference point and without one they are not sent") {
  Rig r(keyed_with());
  for (int i = 0; i < 600; ++i) r.step();  // 6 s at 0.2 Hz
  const auto o = r.gcs.all<ml::GpsGlobalOrigin>();
  const auto h = r.gcs.all<ml::HomePosition>();
  REQUIRE(o.size() >= 1);
  REQUIRE(h.size() == o.size());
  CHECK(o[0].latitude == 535402000);
  CHECK(o[0].longitude == 99686000);
  CHECK(o[0].altitude == 2000);
  CHECK(h[0].latitude == 535402000);
  CHECK(h[0].x == 0);
  CHECK(h[0].q[0] == 1);
  Rig none(keyed_with(false));
  for (int i = 0; i < 600; ++i) none.step();
  CHECK(none.gcs.count(ml::GpsGlobalOrigin::kId) == 0);
}

TEST_CASE("TIMESYNC: the ground's requests are answered and its answers to ours put the fixes on the vehicle clock") {
  Rig r(keyed_with());
  r.gcs.heartbeat();
  r.step();
  // A request from the ground.
  ml::Timesync q;
  q.tc1 = 0;
  q.ts1 = 123456789;
  r.gcs.send(q, false);
  r.gcs.frames.clear();
  const hal::TimeNs asked_at = r.in.now;
  r.step();
  bool answered = false;
  for (const auto& t : r.gcs.all<ml::Timesync>()) {
    if (t.tc1 != 0) {
      answered = true;
      CHECK(t.ts1 == 123456789);
      CHECK(t.tc1 == asked_at);
    }
  }
  CHECK(answered);
  // Our request (tc1 0, ts1 our clock): the ground's clock runs 7 s behind ours.
  const hal::TimeNs behind = 7 * hal::kNsPerS;
  r.gcs.frames.clear();
  for (int i = 0; i < 250 && r.gcs.all<ml::Timesync>().empty(); ++i) r.step();
  const auto ours = r.gcs.all<ml::Timesync>();
  REQUIRE(ours.size() == 1);
  CHECK(ours[0].tc1 == 0);
  ml::Timesync a;
  a.tc1 = ours[0].ts1 + 5 * kMs - behind;  // answered 5 ms later on its clock (10 ms round trip)
  a.ts1 = ours[0].ts1;
  a.target_system = 1;
  r.in.now = ours[0].ts1 + 10 * kMs;  // the answer arrives 10 ms after our request
  r.gcs.send(a, true);  // with a key an answer counts only signed
  r.step();
  CHECK(r.link.counters().timesync_offsets == 1);
  CHECK(r.link.counters().timesync_rejected == 0);
  // A fix stamped on the ground's clock 20 ms ago lands on ours.
  ml::VisionPositionEstimate v;
  v.usec = static_cast<std::uint64_t>((r.in.now - behind - 20 * kMs) / 1000);
  v.x = 1;
  r.gcs.send(v, true);
  r.step();
  estimation::fusion::TrackerInput fix;
  REQUIRE(r.tracker.try_pop(fix));
  CHECK(std::llabs(fix.t - (r.in.now - 10 * kMs - 20 * kMs)) <= 6 * kMs);
}

TEST_CASE("the whole default telemetry with the reference point and TIMESYNC, signed, stays under half a 57600-baud radio") {
  Rig r(keyed_with());
  r.in.position_valid = true;
  for (int i = 0; i < 1000; ++i) {  // 10 s, the ground station's heartbeat each second
    if (i % 100 == 0) r.gcs.heartbeat();
    r.step(10 * kMs);
  }
  CHECK(r.gcs.count(ml::GpsGlobalOrigin::kId) >= 2);
  CHECK(r.gcs.count(ml::Timesync::kId) >= 5);
  const double per_s = static_cast<double>(r.link.counters().bytes_out) / 10.0;
  const double radio = 57600.0 / 10.0;
  INFO("telemetry " << per_s << " B/s of the radio's " << radio);
  CHECK(per_s < 0.5 * radio);
}

TEST_CASE("a TIMESYNC offset applies only to fixes from the system that measured it") {
  Rig r(keyed_with());
  r.gcs.heartbeat();
  r.step();
  r.gcs.frames.clear();
  for (int i = 0; i < 250 && r.gcs.all<ml::Timesync>().empty(); ++i) r.step();
  const auto ours = r.gcs.all<ml::Timesync>();
  REQUIRE(ours.size() == 1);
  ml::Timesync a;
  a.tc1 = ours[0].ts1 - 7 * hal::kNsPerS;  // system 255's clock: 7 s behind (no round trip)
  a.ts1 = ours[0].ts1;
  r.in.now = ours[0].ts1;
  r.gcs.send(a, true, 255);
  r.step();
  REQUIRE(r.link.counters().timesync_offsets == 1);
  // System 42 (a tracker station) stamps on our clock: no offset for it.
  ml::VisionPositionEstimate v;
  v.usec = static_cast<std::uint64_t>((r.in.now - 20 * kMs) / 1000);
  r.gcs.send(v, true, 42);
  r.step();
  estimation::fusion::TrackerInput fix;
  REQUIRE(r.tracker.try_pop(fix));
  CHECK(fix.t == r.in.now - 10 * kMs - 20 * kMs);
  // The same stamp from system 255 is 7 s in our future: refused.
  r.gcs.send(v, true, 255);
  r.step();
  CHECK_FALSE(r.tracker.try_pop(fix));
  CHECK(r.link.counters().fixes_future == 1);
}

TEST_CASE("a stored capture goes out as CAMERA_IMAGE_CAPTURED with its place, attitude and id, and its local pose as text") {
  Rig r(keyed_with());
  r.step();  // the link's boot time: 1 s
  CapturedImage c;
  c.id = 12;
  c.t = 3 * hal::kNsPerS + 250 * hal::kNsPerMs;
  c.wall_ns = kUnixNs + 5;
  c.x = 4.0;
  c.y = -3.0;
  c.z = 1.5;
  c.yaw = 3.14159265358979323846 / 2;  // facing W's +y: west in NED, since W's x is north
  c.position_valid = true;
  REQUIRE(r.link.image_captured(c));
  r.step();
  const auto m = r.gcs.all<ml::CameraImageCaptured>();
  REQUIRE(m.size() == 1);
  double lat = 0, lon = 0, alt = 0;
  control::geodetic_of(kRef, 4.0, -3.0, 1.5, lat, lon, alt);
  CHECK(m[0].lat == static_cast<std::int32_t>(std::lround(lat * 1e7)));
  CHECK(m[0].lon == static_cast<std::int32_t>(std::lround(lon * 1e7)));
  CHECK(m[0].alt == static_cast<std::int32_t>(std::lround(alt * 1000)));
  CHECK(m[0].relative_alt == 1500);
  CHECK(m[0].time_boot_ms == 2250);
  CHECK(m[0].time_utc == static_cast<std::uint64_t>((kUnixNs + 5) / 1000));
  CHECK(m[0].image_index == 12);
  CHECK(m[0].capture_result == 1);
  CHECK(std::string(m[0].file_url.data()) == "images/0000000012.pgm");
  // Yaw +90 degrees in FLU/W is -90 in FRD/NED: q = (cos 45, 0, 0, -sin 45).
  CHECK(m[0].q[0] == Approx(std::sqrt(0.5)));
  CHECK(m[0].q[1] == Approx(0).margin(1e-6));
  CHECK(m[0].q[2] == Approx(0).margin(1e-6));
  CHECK(m[0].q[3] == Approx(-std::sqrt(0.5)));
  bool pose_text = false;
  for (const auto& t : r.gcs.all<ml::Statustext>()) {
    pose_text |= std::string(t.text.data(), strnlen(t.text.data(), 50)) == "capture 12: x 4.00 y -3.00 z 1.50 m yaw 90 deg";
  }
  CHECK(pose_text);
  CHECK(r.link.counters().captures_reported == 1);
}

TEST_CASE("without a reference point or a valid position a capture is reported with its place unknown") {
  Rig r(keyed_with(false));
  CapturedImage c;
  c.id = 3;
  c.z = 1.2;
  c.position_valid = true;
  REQUIRE(r.link.image_captured(c));
  c.id = 4;
  c.position_valid = false;
  REQUIRE(r.link.image_captured(c));
  r.step();
  const auto m = r.gcs.all<ml::CameraImageCaptured>();
  REQUIRE(m.size() == 2);
  CHECK(m[0].lat == 0);
  CHECK(m[0].lon == 0);
  CHECK(m[0].relative_alt == 1200);
  CHECK(m[1].image_index == 4);
  bool invalid_text = false;
  for (const auto& t : r.gcs.all<ml::Statustext>()) {
    invalid_text |= std::string(t.text.data(), strnlen(t.text.data(), 50)) == "capture 4: position not valid";
  }
  CHECK(invalid_text);
  // More than the queue holds within one step: the rest counted, never waited for.
  for (int k = 0; k < 10; ++k) r.link.image_captured(c);
  CHECK(r.link.counters().captures_dropped == 2);
}

TEST_CASE("with a vehicle key the TIMESYNC answer goes out signed and verifies at the ground station") {
  Rig r;
  r.gcs.heartbeat();
  r.step();
  ml::Timesync q;
  q.tc1 = 0;
  q.ts1 = 987654321;
  r.gcs.send(q, false);  // a request needs no signature (a read)
  r.gcs.frames.clear();
  r.step();
  int answers = 0;
  for (const ml::Frame& f : r.gcs.frames) {
    ml::Timesync t;
    if (!ml::decode(f, t) || t.tc1 == 0) continue;
    ++answers;
    CHECK(t.ts1 == 987654321);
    CHECK(f.is_signed);
    CHECK(f.auth == ml::Auth::verified);
  }
  CHECK(answers == 1);
  CHECK(r.link.counters().timesync_requests_answered == 1);
}

namespace {
// Steps until the vehicle's own TIMESYNC request goes out; returns it.
ml::Timesync vehicle_timesync_request(Rig& r) {
  r.gcs.frames.clear();
  for (int i = 0; i < 250 && r.gcs.all<ml::Timesync>().empty(); ++i) r.step();
  const auto ours = r.gcs.all<ml::Timesync>();
  REQUIRE(ours.size() == 1);
  return ours[0];
}
}  // namespace

TEST_CASE("with a vehicle key an unsigned or badly signed TIMESYNC answer sets no clock offset and is counted") {
  Rig r(keyed_with());
  r.gcs.heartbeat();
  r.step();
  const ml::Timesync ours = vehicle_timesync_request(r);
  ml::Timesync a;
  a.tc1 = ours.ts1 - 7 * hal::kNsPerS;  // a clock 7 s behind ours
  a.ts1 = ours.ts1;
  a.target_system = 1;
  r.in.now = ours.ts1 + 10 * kMs;
  r.gcs.send(a, false);  // unsigned
  r.step();
  CHECK(r.link.counters().timesync_unsigned == 1);
  CHECK(r.link.counters().timesync_offsets == 0);
  ml::SigningKey other = vehicle_key();
  other[0] ^= 0xFF;
  r.gcs.signer.key = other;  // signed, but not with the vehicle's key
  r.gcs.send(a, true);
  r.gcs.signer.key = vehicle_key();
  r.step();
  CHECK(r.link.counters().timesync_bad_signature == 1);
  CHECK(r.link.counters().timesync_offsets == 0);
  // Without an offset the ground's fix stamped on its own clock (7 s behind) is refused as stale.
  ml::VisionPositionEstimate v;
  v.usec = static_cast<std::uint64_t>((r.in.now - 7 * hal::kNsPerS) / 1000);
  r.gcs.send(v, true);
  r.step();
  estimation::fusion::TrackerInput fix;
  CHECK_FALSE(r.tracker.try_pop(fix));
  CHECK(r.link.counters().fixes_stale == 1);
  // The same answer signed with the vehicle key sets it.
  r.gcs.send(a, true);
  r.step();
  CHECK(r.link.counters().timesync_offsets == 1);
}

TEST_CASE("without a vehicle key an unsigned TIMESYNC answer sets the clock offset as before") {
  GroundLinkConfig c = keyed_with();
  c.have_key = false;
  Rig r(c);
  r.gcs.heartbeat();
  r.step();
  const ml::Timesync ours = vehicle_timesync_request(r);
  ml::Timesync a;
  a.tc1 = ours.ts1 - 7 * hal::kNsPerS;
  a.ts1 = ours.ts1;
  r.in.now = ours.ts1 + 10 * kMs;
  r.gcs.send(a, false);
  r.step();
  CHECK(r.link.counters().timesync_offsets == 1);
  CHECK(r.link.counters().timesync_unsigned == 0);
}

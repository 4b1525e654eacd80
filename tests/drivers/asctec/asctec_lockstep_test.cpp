// The real AscTec link against the LL emulator in lockstep on a virtual
// clock: no thread, no pty, no real time (asctec_lockstep_rig.hpp).
#include <catch2/catch.hpp>
#include <cstdlib>
#include <memory>

#include "tests/drivers/asctec/asctec_lockstep_rig.hpp"

using namespace drivers::asctec;
using namespace asctec_lockstep;

TEST_CASE("in lockstep the AscTec link polls at 50 Hz and stamps each sample when the LL read it") {
  Lockstep r;
  r.command_period = 20 * hal::kNsPerMs;
  r.run_for(5 * hal::kNsPerS);
  CHECK(r.clock.now() == kStart + static_cast<hal::TimeNs>(r.ticks) * kTick);  // the link never moved time

  const AsctecLinkStatus st = r.drv.status();
  CHECK(st.state == AsctecLinkState::alive);
  CHECK(st.connects == 1);
  CHECK(st.polls == 250);  // 5 s at 50 Hz, the first at once
  CHECK(r.emu.polls() == 250);
  // Every poll answered but the last, whose frame is still on the wire.
  REQUIRE(r.answered.size() == 250);
  REQUIRE(r.heights.size() >= 249);
  CHECK(r.imu_samples == r.heights.size());
  CHECK(r.battery_samples >= 49);  // the slow set every 5th poll
  CHECK(r.battery_samples <= 50);

  const hal::TimeNs byte = r.link.byte_time();
  for (std::size_t i = 0; i < r.heights.size(); ++i) {
    const Sample& s = r.heights[i];
    const hal::TimeNs truth = r.answered[i];
    // The stamp is when the frame's first byte left the LL: after the state was
    // read, by the frames sent before it in the same answer (LL_STATUS, 27
    // bytes, on slow polls) and less than a tick of read quantisation.
    CHECK(s.t_ns >= truth);
    CHECK(s.t_ns < truth + kTick + 40 * byte);
    CHECK(s.height_m == Approx(vehicle_at(truth).height_m).margin(1e-3));
    CHECK(s.roll_rad == Approx(vehicle_at(truth).roll_rad).margin(1e-4));
    if (i > 0) CHECK(std::llabs(s.t_ns - r.heights[i - 1].t_ns - 20 * hal::kNsPerMs) < kTick + 40 * byte);
  }

  // Commands every 20 ms: each acknowledged before the next is due.
  CHECK(st.commands_sent >= 249);
  CHECK(st.acks == st.commands_sent);
  CHECK(r.emu.commands_accepted() == st.commands_sent);
  CHECK(st.fault(AsctecFault::ack_timeout) == 0);

  const drivers::DriverStatus d = r.drv.driver_status();
  CHECK(d.driver == "asctec");
  CHECK(d.state == "alive");
  CHECK(d.connected);
  CHECK(d.published == st.frames);
  CHECK(d.last_message_ns == r.heights.back().t_ns);
  CHECK(d.rate_hz == Approx(80.0).margin(2.0));  // 50 IMU_CALCDATA + 10 x (LL_STATUS, RC_DATA, CTRL_OUT)
  CHECK(d.total_faults() == 0);
  CHECK(d.total_codec_errors() == 0);
}

TEST_CASE("in lockstep the AscTec link recovers when the LL is unplugged and plugged back") {
  Lockstep r;
  r.run_for(hal::kNsPerS);
  const std::size_t before = r.heights.size();
  REQUIRE(before >= 48);
  const hal::TimeNs plugged_at = r.clock.now() + kTick + 500 * hal::kNsPerMs;
  r.emu.disconnect_for(500 * hal::kNsPerMs);
  r.run_for(2 * hal::kNsPerS);

  const AsctecLinkStatus st = r.drv.status();
  CHECK(st.state == AsctecLinkState::alive);
  CHECK(st.connects == 2);
  CHECK(st.fault(AsctecFault::disconnected) >= 1);
  CHECK(st.fault(AsctecFault::open_failed) >= 4);  // every 100 ms while it was away
  CHECK(st.fault(AsctecFault::open_failed) <= 6);
  CHECK(r.emu.power_ups() == 2);
  REQUIRE(r.heights.size() > before + 60);
  const Sample& first_after = r.heights[before];
  CHECK(first_after.t_ns > plugged_at);
  CHECK(first_after.t_ns - plugged_at < 100 * hal::kNsPerMs + 20 * hal::kNsPerMs);  // a reopen period and a frame
  const hal::TimeNs byte = r.link.byte_time();
  for (std::size_t i = before + 1; i < r.heights.size(); ++i) {
    CHECK(std::llabs(r.heights[i].t_ns - r.heights[i - 1].t_ns - 20 * hal::kNsPerMs) < kTick + 40 * byte);
  }
}

TEST_CASE("in lockstep a stalled LL makes the link dead after dead_after and alive again when it answers") {
  Lockstep r;
  r.run_for(hal::kNsPerS);
  const hal::TimeNs stalled_at = r.clock.now() + kTick;
  r.emu.stall_for(500 * hal::kNsPerMs);
  hal::TimeNs dead_at = 0;
  for (int i = 0; i < 500 && dead_at == 0; ++i) {
    r.tick();
    if (r.drv.status().state == AsctecLinkState::dead) dead_at = r.clock.now();
  }
  REQUIRE(dead_at > 0);
  // dead_after (200 ms) from the last frame, which came at most a poll period before the stall.
  CHECK(dead_at - stalled_at > 200 * hal::kNsPerMs - 20 * hal::kNsPerMs);
  CHECK(dead_at - stalled_at <= 200 * hal::kNsPerMs + kTick);
  r.run_for(hal::kNsPerS);
  const AsctecLinkStatus st = r.drv.status();
  CHECK(st.fault(AsctecFault::link_dead) == 1);
  CHECK(st.state == AsctecLinkState::alive);
  CHECK(st.connects == 1);  // a stall is not a disconnect: the port stays open
}

namespace {
struct Outcome {
  std::vector<Sample> heights;
  AsctecLinkStatus status;
};

Outcome faulty_run() {
  auto r = std::make_unique<Lockstep>();
  r->command_period = 20 * hal::kNsPerMs;
  r->run_for(500 * hal::kNsPerMs);
  r->emu.corrupt_crcs(3);
  r->run_for(200 * hal::kNsPerMs);
  r->emu.truncate_frames(2);
  r->run_for(200 * hal::kNsPerMs);
  r->emu.inject_garbage(30);
  r->emu.wrong_replies(1);
  r->run_for(200 * hal::kNsPerMs);
  r->emu.drop_acks(2);
  r->run_for(300 * hal::kNsPerMs);
  r->emu.disconnect_for(300 * hal::kNsPerMs);
  r->run_for(hal::kNsPerS);
  return {r->heights, r->drv.status()};
}
}  // namespace

TEST_CASE("two lockstep AscTec runs with the same faults give identical samples and counters") {
  const Outcome a = faulty_run();
  const Outcome b = faulty_run();
  REQUIRE(a.heights.size() > 80);
  CHECK(a.status.codec_error(drivers::asctec::AsctecError::bad_crc) >= 3);
  CHECK(a.status.fault(AsctecFault::ack_timeout) >= 2);
  CHECK(a.status.fault(AsctecFault::unknown_packet) == 1);
  CHECK(a.status.connects == 2);
  CHECK(a.heights == b.heights);
  CHECK(a.status.faults == b.status.faults);
  CHECK(a.status.codec_errors == b.status.codec_errors);
  CHECK(a.status.frames == b.status.frames);
  CHECK(a.status.acks == b.status.acks);
}

// The vehicle's MAVLink endpoint against a ground station that is simply the
// codec on the other side of an in-process datagram pair.
#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>
#include <string>

#include "firmware/ground_link/flight_commands.hpp"
#include "firmware/ground_link/ground_link.hpp"
#include "tests/firmware/ground_link/link_rig.hpp"

using namespace firmware;
using namespace test_ground_link;
using estimation::fusion::TrackerInput;

namespace {

std::string text_of(const ml::Statustext& s) { return std::string(s.text.data(), strnlen(s.text.data(), s.text.size())); }

ml::CommandLong command(std::uint16_t id, float p1 = 0) {
  ml::CommandLong c;
  c.command = id;
  c.param1 = p1;
  c.target_system = 1;
  c.target_component = 1;
  return c;
}

}  // namespace

TEST_CASE("positions and velocities go to NED as north = x, east = -y, down = -z and back") {
  const Ned n = to_ned(1.5, 2.0, 3.0);
  CHECK(n.north == 1.5);
  CHECK(n.east == -2.0);
  CHECK(n.down == -3.0);
  double x = 0, y = 0, z = 0;
  from_ned(n.north, n.east, n.down, x, y, z);
  CHECK(x == 1.5);
  CHECK(y == 2.0);
  CHECK(z == 3.0);
}

TEST_CASE("the FRD attitude in NED is the same rotation as the FLU attitude in W") {
  // S maps W (x, y left, z up) to NED and FLU to FRD; R_ned_frd = S R_w_flu S.
  const Eigen::Matrix3d S = Eigen::Vector3d(1, -1, -1).asDiagonal();
  for (const Eigen::Vector3d& rpy : {Eigen::Vector3d(0.1, -0.2, 0.7), Eigen::Vector3d(-0.3, 0.25, -2.5),
                                   Eigen::Vector3d(0.0, 0.0, 3.0)}) {
    const auto R = [](double r, double p, double y) {
      return (Eigen::AngleAxisd(y, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p, Eigen::Vector3d::UnitY()) *
              Eigen::AngleAxisd(r, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
    };
    const Eigen::Matrix3d expected = S * R(rpy.x(), rpy.y(), rpy.z()) * S;
    const EulerFrd e = to_frd(rpy.x(), rpy.y(), rpy.z());
    CHECK((R(e.roll, e.pitch, e.yaw) - expected).norm() < 1e-12);
  }
  // Turning left (yaw up in W) is turning to the west: a negative NED yaw.
  CHECK(to_frd(0, 0, 0.5).yaw == -0.5);
}

TEST_CASE("the heartbeat says quadrotor, generic autopilot, and the flight phase in its modes") {
  Rig r;
  r.in.phase = control::FlightPhase::to_waypoint;
  r.in.armed = true;
  r.step();
  const auto hbs = r.gcs.all<ml::Heartbeat>();
  REQUIRE(hbs.size() == 1);
  CHECK(hbs[0].type == mav::kTypeQuadrotor);
  CHECK(hbs[0].autopilot == mav::kAutopilotGeneric);
  CHECK(hbs[0].custom_mode == static_cast<std::uint32_t>(control::FlightPhase::to_waypoint));
  CHECK((hbs[0].base_mode & mav::kModeFlagSafetyArmed) != 0);
  CHECK((hbs[0].base_mode & mav::kModeFlagCustomModeEnabled) != 0);
  CHECK(hbs[0].system_status == mav::kStateActive);
  // Telemetry is signed with the vehicle key when one is set.
  CHECK(r.gcs.frames.front().auth == ml::Auth::verified);

  Rig idle;
  idle.in.phase = control::FlightPhase::failsafe_land;
  idle.step();
  const auto h2 = idle.gcs.all<ml::Heartbeat>();
  REQUIRE(h2.size() == 1);
  CHECK((h2[0].base_mode & mav::kModeFlagSafetyArmed) == 0);
  CHECK(h2[0].system_status == mav::kStateCritical);
  const auto ext = idle.gcs.all<ml::ExtendedSysState>();
  REQUIRE(ext.size() == 1);
  CHECK(ext[0].landed_state == mav::kLandedLanding);
}

TEST_CASE("attitude, local position and the battery go out converted and in MAVLink units") {
  Rig r;
  r.in.position_valid = true;
  r.in.x = 4;
  r.in.y = 1;
  r.in.z = 2.5;
  r.in.vx = 0.5;
  r.in.vy = -0.25;
  r.in.vz = 0.1;
  r.in.roll = 0.05;
  r.in.pitch = 0.1;
  r.in.yaw = 0.3;
  r.in.yaw_rate = 0.2;
  r.in.battery_v = 11.874;
  r.in.battery_remaining_pct = 64;
  r.step();
  const auto lp = r.gcs.all<ml::LocalPositionNed>();
  REQUIRE(lp.size() == 1);
  CHECK(lp[0].x == 4.0f);
  CHECK(lp[0].y == -1.0f);
  CHECK(lp[0].z == -2.5f);
  CHECK(lp[0].vy == 0.25f);
  CHECK(lp[0].vz == -0.1f);
  const auto at = r.gcs.all<ml::Attitude>();
  REQUIRE(at.size() == 1);
  CHECK(at[0].roll == 0.05f);
  CHECK(at[0].pitch == -0.1f);
  CHECK(at[0].yaw == -0.3f);
  CHECK(at[0].yawspeed == -0.2f);
  const auto ss = r.gcs.all<ml::SysStatus>();
  REQUIRE(ss.size() == 1);
  CHECK(ss[0].voltage_battery == 11874);
  CHECK(ss[0].battery_remaining == 64);
  const auto bs = r.gcs.all<ml::BatteryStatus>();
  REQUIRE(bs.size() == 1);
  CHECK(bs[0].voltages[0] == 11874);
  CHECK(bs[0].voltages[1] == 0xFFFF);
  CHECK(bs[0].battery_remaining == 64);

  // No valid position: no LOCAL_POSITION_NED (rather than a wrong one).
  Rig lost;
  lost.in.position_valid = false;
  lost.step();
  CHECK(lost.gcs.count(ml::LocalPositionNed::kId) == 0);
  CHECK(lost.gcs.count(ml::Attitude::kId) == 1);
}

TEST_CASE("each stream goes out at its configured rate") {
  GroundLinkConfig c = keyed();
  c.rates.attitude = 25;
  c.rates.battery_status = 0;  // off
  Rig r(c);
  r.in.position_valid = true;
  for (int i = 0; i < 1000; ++i) r.step(10 * kMs);  // 10 s at 100 Hz
  CHECK(r.gcs.count(ml::Heartbeat::kId) == 10);
  CHECK(r.gcs.count(ml::SysStatus::kId) == 10);
  CHECK(r.gcs.count(ml::BatteryStatus::kId) == 0);
  CHECK(r.gcs.count(ml::Attitude::kId) == 250);
  CHECK(r.gcs.count(ml::LocalPositionNed::kId) == 100);
  CHECK(r.gcs.count(ml::ExtendedSysState::kId) == 10);
}

TEST_CASE("arming, disarming and a phase change send the heartbeat and the landed state at once") {
  Rig r;
  r.in.phase = control::FlightPhase::landing;
  r.in.armed = true;
  r.step();  // the first of each stream
  for (int i = 0; i < 20; ++i) r.step();  // 0.2 s: nothing due at 1 Hz
  REQUIRE(r.gcs.count(ml::Heartbeat::kId) == 1);
  REQUIRE(r.gcs.count(ml::ExtendedSysState::kId) == 1);
  r.in.phase = control::FlightPhase::disarmed;  // touched down and disarmed: the image may exit now
  r.in.armed = false;
  r.step();
  const auto hbs = r.gcs.all<ml::Heartbeat>();
  REQUIRE(hbs.size() == 2);
  CHECK((hbs[1].base_mode & mav::kModeFlagSafetyArmed) == 0);
  CHECK(hbs[1].custom_mode == static_cast<std::uint32_t>(control::FlightPhase::disarmed));
  const auto ext = r.gcs.all<ml::ExtendedSysState>();
  REQUIRE(ext.size() == 2);
  CHECK(ext[1].landed_state == mav::kLandedOnGround);
  // No change: the 1 Hz rate again, counted from the extra one.
  for (int i = 0; i < 99; ++i) r.step();
  CHECK(r.gcs.count(ml::Heartbeat::kId) == 2);
  r.step();
  CHECK(r.gcs.count(ml::Heartbeat::kId) == 3);
}

TEST_CASE("the default telemetry, signed, fits a 57600-baud radio with room to spare") {
  Rig r;
  r.in.position_valid = true;
  for (int i = 0; i < 1000; ++i) r.step(10 * kMs);  // 10 s
  std::size_t bytes = 0;
  // Bytes counted from the frames as encoded (the endpoint's own count).
  bytes = r.link.counters().bytes_out;
  const double per_s = static_cast<double>(bytes) / 10.0;
  const double radio = 57600.0 / 10.0;  // 8N1: ten bits a byte
  INFO("telemetry " << per_s << " B/s of the radio's " << radio);
  CHECK(per_s > 500);          // it is really sending (24 frames/s)
  CHECK(per_s < 0.5 * radio);  // half the air time left for the uplink and retries
}

TEST_CASE("a ground-station heartbeat keeps the link alive until the timeout passes") {
  Rig r;
  r.step();
  CHECK_FALSE(r.link.link_alive());
  ml::Heartbeat not_gcs;
  not_gcs.type = mav::kTypeQuadrotor;  // another vehicle's heartbeat is no ground station
  r.gcs.send(not_gcs, false);
  r.step();
  CHECK_FALSE(r.link.link_alive());
  r.gcs.heartbeat();
  r.step();
  CHECK(r.link.link_alive());
  CHECK(r.link.counters().gcs_heartbeats == 1);
  for (int i = 0; i < 290; ++i) r.step();  // 2.9 s later: still within 3 s
  CHECK(r.link.link_alive());
  for (int i = 0; i < 20; ++i) r.step();
  CHECK_FALSE(r.link.link_alive());
  CHECK(r.link.counters().link_losses == 1);
  r.gcs.heartbeat();
  r.step();
  CHECK(r.link.link_alive());
}

TEST_CASE("a vision position in NED reaches the tracker ring in W with its measurement time and sigma") {
  Rig r;
  ml::VisionPositionEstimate v;
  v.usec = static_cast<std::uint64_t>((r.in.now - 40 * kMs) / 1000);
  v.x = 3;
  v.y = -2;
  v.z = -1.5;
  v.covariance.fill(0);
  v.covariance[0] = 0.0004f;   // xx
  v.covariance[6] = 0.0009f;   // yy (the largest)
  v.covariance[11] = 0.0001f;  // zz
  r.gcs.send(v, true);
  r.step();
  TrackerInput fix;
  REQUIRE(r.tracker.try_pop(fix));
  CHECK(fix.t == r.in.now - 10 * kMs - 40 * kMs);
  CHECK(fix.p.x() == Approx(3));
  CHECK(fix.p.y() == Approx(2));
  CHECK(fix.p.z() == Approx(1.5));
  CHECK(fix.sigma == Approx(0.03).epsilon(1e-4));

  ml::AttPosMocap m;
  m.time_usec = static_cast<std::uint64_t>(r.in.now / 1000);
  m.x = -1;
  m.y = 0.5;
  m.z = -2;
  r.gcs.send(m, true);  // no covariance: the configured sigma
  r.step();
  REQUIRE(r.tracker.try_pop(fix));
  CHECK(fix.p.y() == Approx(-0.5));
  CHECK(fix.p.z() == Approx(2));
  CHECK(fix.sigma == keyed().default_fix_sigma);
  CHECK(r.link.counters().fixes == 2);
}

TEST_CASE("position fixes too old, from the future or not finite are refused and counted") {
  Rig r;
  ml::VisionPositionEstimate v;
  v.usec = static_cast<std::uint64_t>((r.in.now - 800 * kMs) / 1000);
  r.gcs.send(v, true);
  v.usec = static_cast<std::uint64_t>((r.in.now + 200 * kMs) / 1000);
  r.gcs.send(v, true);
  v.usec = static_cast<std::uint64_t>(r.in.now / 1000);
  v.x = std::numeric_limits<float>::quiet_NaN();
  r.gcs.send(v, true);
  r.step();
  TrackerInput fix;
  CHECK_FALSE(r.tracker.try_pop(fix));
  CHECK(r.link.counters().fixes_stale == 1);
  CHECK(r.link.counters().fixes_future == 1);
  CHECK(r.link.counters().fixes_not_finite == 1);
}

TEST_CASE("a signed mission start reaches the flight and is acknowledged as accepted") {
  Rig r;
  r.gcs.send(command(mav::kCmdMissionStart), true);
  r.step();
  REQUIRE(r.sink.got.size() == 1);
  CHECK(r.sink.got[0] == GroundCommand::mission_start);
  const auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].command == mav::kCmdMissionStart);
  CHECK(acks[0].result == mav::kResultAccepted);
  CHECK(acks[0].target_system == 255);
  CHECK(acks[0].target_component == 190);
  CHECK(r.link.counters().commands_accepted == 1);
}

TEST_CASE("every supported command maps to its ground command") {
  Rig r;
  r.gcs.send(command(mav::kCmdComponentArmDisarm, 1), true);
  r.gcs.send(command(mav::kCmdComponentArmDisarm, 0), true);
  r.gcs.send(command(mav::kCmdNavTakeoff), true);
  r.gcs.send(command(mav::kCmdNavLand), true);
  r.gcs.send(command(mav::kCmdDoPauseContinue, 0), true);
  r.gcs.send(command(mav::kCmdDoPauseContinue, 1), true);
  r.gcs.send(command(mav::kCmdMissionStart), true);
  r.step();
  const std::vector<GroundCommand> want{GroundCommand::arm,  GroundCommand::disarm, GroundCommand::take_off,
                                        GroundCommand::land, GroundCommand::hold,   GroundCommand::resume,
                                        GroundCommand::mission_start};
  CHECK(r.sink.got == want);
  CHECK(r.gcs.count(ml::CommandAck::kId) == 7);
}

TEST_CASE("an unsigned command is denied, counted, explained and never reaches the flight") {
  Rig r;
  r.gcs.send(command(mav::kCmdNavLand), false);
  r.step();
  CHECK(r.sink.got.empty());
  const auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].result == mav::kResultDenied);
  CHECK(acks[0].result_param2 == static_cast<std::int32_t>(CommandDenial::not_signed));
  CHECK(r.link.counters().commands_unsigned == 1);
  r.step();
  const auto texts = r.gcs.all<ml::Statustext>();
  REQUIRE(texts.size() == 1);
  CHECK(text_of(texts[0]) == "cmd 21 denied: unsigned");
}

TEST_CASE("a command signed with another key is denied as a bad signature") {
  Rig r;
  r.gcs.signer.key[0] ^= 0xFF;
  r.gcs.send(command(mav::kCmdMissionStart), true);
  r.step();
  r.step();
  CHECK(r.sink.got.empty());
  const auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].result == mav::kResultDenied);
  CHECK(acks[0].result_param2 == static_cast<std::int32_t>(CommandDenial::bad_signature));
  CHECK(r.link.counters().commands_bad_signature == 1);
  const auto texts = r.gcs.all<ml::Statustext>();
  REQUIRE(texts.size() == 1);
  CHECK(text_of(texts[0]).find("signature") != std::string::npos);
}

TEST_CASE("a replayed signed command is denied the second time") {
  Rig r;
  const auto frame = r.gcs.encode(command(mav::kCmdNavLand), true);
  r.wire.to_vehicle.push_back(frame);
  r.step();
  r.wire.to_vehicle.push_back(frame);  // the same bytes again: an attacker's recording
  r.step();
  r.step();
  REQUIRE(r.sink.got.size() == 1);
  const auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 2);
  CHECK(acks[0].result == mav::kResultAccepted);
  CHECK(acks[0].result_param2 == 0);
  CHECK(acks[1].result == mav::kResultDenied);
  CHECK(acks[1].result_param2 == static_cast<std::int32_t>(CommandDenial::replayed));
  CHECK(r.link.counters().commands_replayed == 1);
}

TEST_CASE("without a vehicle key every command is denied, signed or not") {
  GroundLinkConfig c;
  c.have_key = false;
  Rig r(c);
  r.gcs.send(command(mav::kCmdNavLand), true);
  r.step();
  CHECK(r.sink.got.empty());
  const auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].result == mav::kResultDenied);
  CHECK(acks[0].result_param2 == static_cast<std::int32_t>(CommandDenial::no_key));
}

TEST_CASE("unknown commands and those the flight cannot take are answered unsupported") {
  Rig r;
  r.gcs.send(command(176), true);  // MAV_CMD_DO_SET_MODE: not ours
  r.step();
  r.sink.answer = CommandOutcome::unsupported;
  r.gcs.send(command(mav::kCmdDoPauseContinue, 0), true);
  r.step();
  r.sink.answer = CommandOutcome::busy;
  r.gcs.send(command(mav::kCmdNavLand), true);
  r.step();
  const auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 3);
  CHECK(acks[0].result == mav::kResultUnsupported);
  CHECK(acks[1].result == mav::kResultUnsupported);
  CHECK(acks[2].result == mav::kResultTemporarilyRejected);
  CHECK(r.link.counters().commands_unsupported == 2);
  CHECK(r.link.counters().commands_busy == 1);
}

TEST_CASE("COMMAND_INT carries the same commands as COMMAND_LONG, signed only, and is answered alike") {
  Rig r;
  auto as_int = [](std::uint16_t id, float p1, std::uint8_t target) {
    ml::CommandInt c;
    c.command = id;
    c.param1 = p1;
    c.frame = 1;  // MAV_FRAME_LOCAL_NED: no command here uses the position
    c.x = 123;
    c.target_system = target;
    c.target_component = 1;
    return c;
  };
  r.gcs.send(as_int(mav::kCmdDoPauseContinue, 0, 1), true);
  r.step();
  r.gcs.send(as_int(mav::kCmdNavLand, 0, 1), false);  // unsigned
  r.step();
  r.gcs.send(as_int(mav::kCmdNavLand, 0, 7), true);  // another vehicle's
  r.step();
  r.gcs.send(as_int(mav::kCmdMissionStart, 0, 0), true);  // broadcast
  r.step();
  const std::vector<GroundCommand> want{GroundCommand::hold, GroundCommand::mission_start};
  CHECK(r.sink.got == want);
  const auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 3);
  CHECK(acks[0].command == mav::kCmdDoPauseContinue);
  CHECK(acks[0].result == mav::kResultAccepted);
  CHECK(acks[1].command == mav::kCmdNavLand);
  CHECK(acks[1].result == mav::kResultDenied);
  CHECK(acks[2].command == mav::kCmdMissionStart);
  CHECK(acks[2].result == mav::kResultAccepted);
  CHECK(r.link.counters().commands_unsigned == 1);
  CHECK(r.link.counters().commands_not_for_us == 1);
}

TEST_CASE("a command for another system is not answered") {
  Rig r;
  auto c = command(mav::kCmdNavLand);
  c.target_system = 7;
  r.gcs.send(c, true);
  r.step();
  CHECK(r.sink.got.empty());
  CHECK(r.gcs.count(ml::CommandAck::kId) == 0);
  CHECK(r.link.counters().commands_not_for_us == 1);
}

TEST_CASE("a new failsafe latch and a refused request are told to the ground station") {
  Rig r;
  r.in.refusals = 4;  // refused before the link came up: not news
  r.in.refusal = "old";
  r.step();
  CHECK(r.gcs.count(ml::Statustext::kId) == 0);
  r.in.latched = control::FailsafeAction::land_here;
  r.in.latched_reasons = control::kPositionLost;
  r.step();
  r.step();  // the same latch again: said once
  r.in.refusals = 5;
  r.in.refusal = "preflight: required device down: urg";
  r.step();
  const auto texts = r.gcs.all<ml::Statustext>();
  REQUIRE(texts.size() == 2);
  CHECK(texts[0].severity == mav::kSeverityCritical);
  CHECK(text_of(texts[0]).find("position-lost") != std::string::npos);
  CHECK(text_of(texts[1]) == "refused: preflight: required device down: urg");
}

TEST_CASE("a flood of garbage is read at most max_datagrams_per_step a step, counted, and the link goes on") {
  GroundLinkConfig c = keyed();
  c.max_datagrams_per_step = 8;
  Rig r(c);
  std::uint32_t lcg = 12345;
  for (int d = 0; d < 20; ++d) {
    std::vector<std::uint8_t> junk(600);
    for (std::uint8_t& b : junk) {
      lcg = lcg * 1664525u + 1013904223u;
      b = static_cast<std::uint8_t>(lcg >> 24);
    }
    junk[100] = 0xFD;  // a false start of a v2 frame among them
    r.wire.to_vehicle.push_back(junk);
  }
  r.gcs.heartbeat();  // behind the flood: reached only once the junk is read
  r.step();
  CHECK(r.link.counters().datagrams_in == 8);  // the rest wait in the port (the kernel's buffer on the vehicle)
  CHECK(r.link.counters().bytes_in == 8 * 600);
  CHECK(r.link.counters().decode_errors > 0);
  CHECK_FALSE(r.link.link_alive());
  r.step();
  r.step();
  CHECK(r.link.counters().datagrams_in == 21);
  CHECK(r.link.counters().gcs_heartbeats == 1);  // the real frame after the garbage still decodes
  CHECK(r.link.link_alive());
}

TEST_CASE("frames the port refuses are counted, and the endpoint goes on") {
  Rig r;
  r.port.refuse_sends = true;
  r.step();
  // heartbeat, sys, battery, attitude, extended, mission current, estimator (no position; no origin without a reference)
  CHECK(r.link.counters().send_failures == 7);
  CHECK(r.link.counters().frames_out == 0);
  r.port.refuse_sends = false;
  r.in.now += hal::kNsPerS;
  r.step();
  CHECK(r.link.counters().frames_out == 7);
}

TEST_CASE("ESTIMATOR_STATUS says which parts of the state are estimated and how well") {
  namespace fu = estimation::fusion;
  Rig r;
  auto source = [&](fu::Source s) -> GroundLinkInputs::SourceState& { return r.in.sources[static_cast<std::size_t>(s)]; };
  r.in.imu_ok = true;
  r.in.position_valid = true;
  r.in.height_valid = true;
  r.in.position_sigma = 0.04;
  r.in.height_sigma = 0.02;
  for (auto s : {fu::Source::ground_camera, fu::Source::laser, fu::Source::mirror_height, fu::Source::baro,
                 fu::Source::tracker}) source(s) = {true, true, fu::OutReason::none};
  r.step();
  auto e = r.gcs.all<ml::EstimatorStatus>();
  REQUIRE(e.size() == 1);
  // attitude, horizontal and vertical velocity, relative and absolute horizontal, absolute and above-floor vertical
  CHECK(e[0].flags == (1 | 2 | 4 | 8 | 16 | 32 | 64));
  CHECK(e[0].pos_horiz_accuracy == Approx(0.04));
  CHECK(e[0].pos_vert_accuracy == Approx(0.02));
  // The tracker lost, then the position: no absolute position, then "constant position" only.
  source(fu::Source::tracker) = {true, false, fu::OutReason::timeout};
  r.in.now += hal::kNsPerS;
  r.step();
  r.in.position_valid = false;
  r.in.now += hal::kNsPerS;
  r.step();
  e = r.gcs.all<ml::EstimatorStatus>();
  REQUIRE(e.size() == 3);
  CHECK(e[1].flags == (1 | 2 | 4 | 8 | 32 | 64));
  CHECK(e[2].flags == (1 | 4 | 32 | 64 | 128));
}

TEST_CASE("a source going out of use is told with its reason, and its return once") {
  namespace fu = estimation::fusion;
  Rig r;
  auto& laser = r.in.sources[static_cast<std::size_t>(fu::Source::laser)];
  laser = {true, true, fu::OutReason::none};
  r.in.sources[static_cast<std::size_t>(fu::Source::rangefinder)] = {false, false, fu::OutReason::disabled};
  r.step();
  r.step();  // no change: no second text
  laser = {true, false, fu::OutReason::innovation};
  r.step();
  laser = {true, false, fu::OutReason::holdoff};  // still out: not news
  r.step();
  laser = {true, true, fu::OutReason::none};
  r.step();
  std::vector<std::string> texts;
  for (const auto& t : r.gcs.all<ml::Statustext>()) texts.push_back(text_of(t));
  const std::vector<std::string> want{"laser in use", "laser out: innovation", "laser in use"};
  CHECK(texts == want);  // a source switched off by configuration says nothing
}

TEST_CASE("ground commands map onto FlightControl's requests, a disarm forced only with 21196") {
  CHECK(flight_request_for(GroundCommand::mission_start) == FlightRequest::start);
  CHECK(flight_request_for(GroundCommand::land) == FlightRequest::land);
  CHECK(flight_request_for(GroundCommand::disarm) == FlightRequest::disarm);
  CHECK(flight_request_for(GroundCommand::disarm, true) == FlightRequest::force_disarm);
  CHECK(flight_request_for(GroundCommand::resume) == FlightRequest::resume);
  CHECK(flight_request_for(GroundCommand::arm) == FlightRequest::arm);
  CHECK(flight_request_for(GroundCommand::take_off) == FlightRequest::take_off);
  CHECK(flight_request_for(GroundCommand::hold) == FlightRequest::hold);
  CHECK(denial_for(control::Refusal::preflight) == CommandDenial::preflight);
  CHECK(denial_for(control::Refusal::in_air) == CommandDenial::in_air);
}

TEST_CASE("the phases the ground station's buttons add keep the older custom modes and report their landed state") {
  // HEARTBEAT custom_mode is the phase's value: appended, the earlier values stay
  // (tests/firmware/ground_link/node_gcs_flight_test.cjs reads 11 and 12).
  CHECK(static_cast<int>(control::FlightPhase::disarmed) == 10);
  CHECK(static_cast<int>(control::FlightPhase::armed_idle) == 11);
  CHECK(static_cast<int>(control::FlightPhase::holding) == 12);
  Rig r;
  r.gcs.heartbeat();
  r.in.armed = true;
  r.in.phase = control::FlightPhase::armed_idle;
  r.step();
  auto states = r.gcs.all<ml::ExtendedSysState>();
  REQUIRE_FALSE(states.empty());
  CHECK(states.back().landed_state == mav::kLandedOnGround);
  r.in.phase = control::FlightPhase::holding;
  r.step();
  states = r.gcs.all<ml::ExtendedSysState>();
  CHECK(states.back().landed_state == mav::kLandedInAir);
  const auto hbs = r.gcs.all<ml::Heartbeat>();
  REQUIRE_FALSE(hbs.empty());
  CHECK(hbs.back().custom_mode == 12);
  CHECK((hbs.back().base_mode & mav::kModeFlagSafetyArmed) != 0);
}

TEST_CASE("a take-off carries param7 as its height (NaN the default) and a disarm param2 21196 as force") {
  Rig r;
  ml::CommandLong t = command(mav::kCmdNavTakeoff);
  t.param7 = 2.5f;
  r.gcs.send(t, true);
  t.param7 = std::nanf("");
  r.gcs.send(t, true);
  ml::CommandLong d = command(mav::kCmdComponentArmDisarm, 0);
  r.gcs.send(d, true);
  d.param2 = kForceArmDisarm;
  r.gcs.send(d, true);
  ml::CommandInt ti;
  ti.command = mav::kCmdNavTakeoff;
  ti.target_system = 1;
  ti.z = 1.75f;
  r.gcs.send(ti, true);
  r.step();
  REQUIRE(r.sink.args.size() == 5);
  CHECK(r.sink.args[0].takeoff_height == Approx(2.5));
  CHECK(std::isnan(r.sink.args[1].takeoff_height));
  CHECK_FALSE(r.sink.args[2].force);
  CHECK(r.sink.args[3].force);
  CHECK(r.sink.args[4].takeoff_height == Approx(1.75));
  CHECK(r.sink.got[4] == GroundCommand::take_off);
}

TEST_CASE("a command the flight answers later is acknowledged with its answer and the reason in result_param2") {
  Rig r;
  r.sink.answer = CommandOutcome::pending;
  r.gcs.send(command(mav::kCmdComponentArmDisarm, 1), true);
  r.step();
  CHECK(r.gcs.count(ml::CommandAck::kId) == 0);  // waiting for the flight
  r.sink.later = {CommandOutcome::refused, CommandDenial::preflight};
  r.step();
  auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].command == mav::kCmdComponentArmDisarm);
  CHECK(acks[0].result == mav::kResultTemporarilyRejected);
  CHECK(acks[0].result_param2 == static_cast<std::int32_t>(CommandDenial::preflight));
  CHECK(acks[0].target_system == 255);
  CHECK(r.link.counters().commands_refused == 1);

  r.gcs.frames.clear();
  r.sink.later = {CommandOutcome::pending, CommandDenial::none};
  ml::CommandLong d = command(mav::kCmdComponentArmDisarm, 0);
  r.gcs.send(d, true);
  r.step();
  r.sink.later = {CommandOutcome::refused, CommandDenial::in_air};
  r.step();
  acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].result == mav::kResultDenied);
  CHECK(acks[0].result_param2 == static_cast<std::int32_t>(CommandDenial::in_air));

  r.gcs.frames.clear();
  r.sink.later = {CommandOutcome::pending, CommandDenial::none};
  r.gcs.send(command(mav::kCmdNavTakeoff), true);
  r.step();
  r.sink.later = {CommandOutcome::accepted, CommandDenial::none};
  r.step();
  acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].command == mav::kCmdNavTakeoff);
  CHECK(acks[0].result == mav::kResultAccepted);
  CHECK(r.link.counters().commands_accepted == 1);
}

TEST_CASE("while a command waits for its answer the next is busy, and one never answered fails after the timeout") {
  Rig r;
  r.sink.answer = CommandOutcome::pending;
  r.gcs.send(command(mav::kCmdComponentArmDisarm, 1), true);
  r.step();
  r.gcs.send(command(mav::kCmdNavTakeoff), true);
  r.step();
  auto acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].command == mav::kCmdNavTakeoff);
  CHECK(acks[0].result == mav::kResultTemporarilyRejected);
  CHECK(r.sink.got.size() == 1);  // the busy one never reached the flight
  CHECK(r.link.counters().commands_busy == 1);
  r.gcs.frames.clear();
  for (int i = 0; i < 60; ++i) r.step();  // 600 ms > command_answer_timeout
  acks = r.gcs.all<ml::CommandAck>();
  REQUIRE(acks.size() == 1);
  CHECK(acks[0].command == mav::kCmdComponentArmDisarm);
  CHECK(acks[0].result == mav::kResultFailed);
  CHECK(acks[0].result_param2 == static_cast<std::int32_t>(CommandDenial::no_answer));
  CHECK(r.link.counters().commands_unanswered == 1);
  bool said = false;
  for (const auto& t : r.gcs.all<ml::Statustext>()) said = said || text_of(t) == "arm: no answer from the flight";
  CHECK(said);
}

TEST_CASE("every refused command says why: unknown, not a flight request here, busy") {
  Rig r;
  r.gcs.send(command(176), true);  // MAV_CMD_DO_SET_MODE
  r.step();
  r.sink.answer = CommandOutcome::unsupported;
  r.gcs.send(command(mav::kCmdComponentArmDisarm, 1), true);
  r.step();
  r.sink.answer = CommandOutcome::busy;
  r.gcs.send(command(mav::kCmdNavLand), true);
  r.step();
  std::vector<std::string> texts;
  for (const auto& t : r.gcs.all<ml::Statustext>()) texts.push_back(text_of(t));
  REQUIRE(texts.size() == 3);
  CHECK(texts[0] == "cmd 176 unsupported");
  CHECK(texts[1] == "arm: unsupported");
  CHECK(texts[2] == "land: busy, try again");
}

TEST_CASE("with a key only signed position fixes reach the tracker: unsigned and badly signed ones are counted and reported") {
  Rig r;
  ml::VisionPositionEstimate v;
  v.usec = static_cast<std::uint64_t>(r.in.now / 1000);
  v.x = 1;
  r.gcs.send(v, false);  // unsigned
  ml::AttPosMocap m;
  m.time_usec = v.usec;
  r.gcs.send(m, false);
  r.step();
  TrackerInput fix;
  CHECK_FALSE(r.tracker.try_pop(fix));
  CHECK(r.link.counters().fixes_unsigned == 2);
  CHECK(r.link.counters().fixes == 0);
  // Signed with another key: a bad signature.
  ml::SigningKey real = r.gcs.signer.key;
  r.gcs.signer.key[0] ^= 0xFF;
  r.gcs.send(v, true);
  r.gcs.signer.key = real;
  r.step();
  CHECK_FALSE(r.tracker.try_pop(fix));
  CHECK(r.link.counters().fixes_bad_signature == 1);
  // Signed with the vehicle's: taken.
  v.usec = static_cast<std::uint64_t>(r.in.now / 1000);
  r.gcs.send(v, true);
  r.step();
  REQUIRE(r.tracker.try_pop(fix));
  CHECK(fix.p.x() == Approx(1));
  CHECK(r.link.counters().fixes == 1);
  // One STATUSTEXT for the burst of refusals (at most one each fix_denial_report).
  std::vector<std::string> texts;
  for (const auto& t : r.gcs.all<ml::Statustext>()) texts.push_back(text_of(t));
  REQUIRE(texts.size() == 1);
  CHECK(texts[0] == "tracker fix denied: unsigned (1 in all)");
  // After the report period a new refusal is told again, with the running count.
  for (int i = 0; i < 510; ++i) r.step();
  r.gcs.frames.clear();
  r.gcs.send(v, false);
  r.step();
  r.step();
  texts.clear();
  for (const auto& t : r.gcs.all<ml::Statustext>()) texts.push_back(text_of(t));
  REQUIRE(texts.size() == 1);
  CHECK(texts[0] == "tracker fix denied: unsigned (4 in all)");
}

TEST_CASE("without a key unsigned position fixes are taken as before") {
  firmware::GroundLinkConfig c;  // no key: nothing can be signed
  Rig r(c);
  ml::VisionPositionEstimate v;
  v.usec = static_cast<std::uint64_t>(r.in.now / 1000);
  r.gcs.send(v, false);
  r.step();
  TrackerInput fix;
  CHECK(r.tracker.try_pop(fix));
  CHECK(r.link.counters().fixes_unsigned == 0);
}

TEST_CASE("a flood from one sender is dropped beyond its budget per step and does not starve another's commands") {
  Rig r;  // the defaults: 128 reads, 32 decoded, 8 per sender a step
  ml::Heartbeat hb;
  hb.type = mav::kTypeGcs;
  for (int step = 0; step < 10; ++step) {
    for (int k = 0; k < 60; ++k) r.gcs.send(hb, false, 200);  // system 200 floods valid frames
    r.gcs.send(command(mav::kCmdNavLand), true);                // system 255's signed command, behind them
    r.step();
  }
  // Every one of the ground station's commands was answered.
  CHECK(r.sink.got.size() == 10);
  CHECK(r.link.counters().commands_accepted == 10);
  CHECK(r.gcs.all<ml::CommandAck>().size() == 10);
  // System 200 got its 8 a step decoded; the other 52 a step were dropped undecoded, counted as its.
  CHECK(r.link.counters().datagrams_in == 610);
  CHECK(r.link.counters().gcs_heartbeats == 80);
  CHECK(r.link.counters().datagrams_rate_limited == 520);
  CHECK(r.link.rate_limited(200) == 520);
  CHECK(r.link.rate_limited(255) == 0);
  CHECK(r.link.counters().datagrams_over_budget == 0);
}

TEST_CASE("without the per-sender budget the same flood starves the command: the overall budget alone is not fair") {
  GroundLinkConfig c = keyed();
  c.max_datagrams_per_sender_per_step = 1000;
  Rig r(c);
  ml::Heartbeat hb;
  hb.type = mav::kTypeGcs;
  for (int step = 0; step < 5; ++step) {
    for (int k = 0; k < 60; ++k) r.gcs.send(hb, false, 200);
    r.gcs.send(command(mav::kCmdNavLand), true);
    r.step();
  }
  CHECK(r.sink.got.empty());  // each step's command came 61st, past the 32 decoded
  CHECK(r.link.counters().datagrams_over_budget == 5 * (61 - 32));
  CHECK(r.link.counters().gcs_heartbeats == 5 * 32);
}

TEST_CASE("datagrams beyond the read budget wait in the port and beyond the decode budget are dropped and counted") {
  GroundLinkConfig c = keyed();
  c.max_datagrams_per_step = 50;
  c.max_decoded_per_step = 20;
  Rig r(c);
  ml::Heartbeat hb;
  hb.type = mav::kTypeGcs;
  for (int k = 0; k < 60; ++k) r.gcs.send(hb, false, static_cast<std::uint8_t>(100 + k));  // 60 senders, one each
  r.step();
  CHECK(r.link.counters().datagrams_in == 50);
  CHECK(r.link.counters().gcs_heartbeats == 20);
  CHECK(r.link.counters().datagrams_over_budget == 30);
  CHECK(r.link.counters().datagrams_rate_limited == 0);
  CHECK(r.wire.to_vehicle.size() == 10);  // the rest: the next step's
  r.step();
  CHECK(r.link.counters().gcs_heartbeats == 30);
}

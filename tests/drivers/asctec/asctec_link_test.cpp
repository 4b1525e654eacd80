// AsctecLink against the LL emulator through a real pseudo-terminal.
#include <unistd.h>

#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <thread>

#include "drivers/asctec/asctec_link.hpp"
#include "hal/posix/monotonic_clock.hpp"
#include "hal/posix/serial/posix_serial_port.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"

using namespace drivers::asctec;
using hal::sim::AsctecEmulator;

namespace {
// The CCNY framework's scaling and signs (what firmware/vehicles/pelican.yaml gives).
constexpr CommandScale kTestScale{2293.578, 460.37235, 4095.0, -1.0, 1.0, 1.0};
constexpr double kDeg = 3.141592653589793 / 180.0;

hal::sim::AsctecVehicleState vehicle() {
  hal::sim::AsctecVehicleState s;
  s.roll_rad = 3 * kDeg;
  s.pitch_rad = -4 * kDeg;  // nose up
  s.yaw_rad = 30 * kDeg;
  s.gyro_rad_s = {0.1, -0.2, 0.3};
  s.acc_m_s2 = {0.5, -0.25, 9.7};
  s.height_m = 1.234;
  s.climb_rate_m_s = 0.25;
  s.battery_v = 11.5;
  s.flying = true;
  return s;
}

struct Rig {
  std::string link = "/tmp/mav_asctec_test_" + std::to_string(::getpid());
  hal::posix::MonotonicClock clock;
  hal::posix::PosixSerialPort port;
  hal::SpscRing<msg::AttitudeSample> attitude{256};
  hal::SpscRing<msg::ImuSample> imu{256};
  hal::SpscRing<msg::HeightSample> height{256};
  hal::SpscRing<msg::BatteryVoltageSample> battery{64};
  hal::SpscRing<msg::RcSample> rc{64};
  hal::SpscRing<msg::FlightStateSample> flight{64};
  hal::SpscRing<msg::ControlOutputSample> ctrl{64};
  AsctecEmulator emu{link, [](hal::TimeNs) { return vehicle(); }};
  std::unique_ptr<AsctecLink> drv;

  void start(AsctecLinkConfig c = AsctecLinkConfig{}) {
    if (c.scale.angle_units_per_rad == 0.0) c.scale = kTestScale;
    REQUIRE(emu.start() == 0);
    c.path = link;
    c.poll_rate_hz = 50;
    c.dead_after = 300 * hal::kNsPerMs;  // generous: the test machine is shared
    c.ack_timeout = 300 * hal::kNsPerMs;
    c.reopen_period = 30 * hal::kNsPerMs;
    AsctecSinks sinks;
    sinks.attitude = &attitude;
    sinks.imu = &imu;
    sinks.height = &height;
    sinks.battery = &battery;
    sinks.rc = &rc;
    sinks.flight_state = &flight;
    sinks.ctrl_out = &ctrl;
    drv = std::make_unique<AsctecLink>(port, clock, c, sinks);
    drv->start();
  }
  void drain() {
    msg::AttitudeSample a;
    msg::ImuSample i;
    msg::HeightSample h;
    msg::BatteryVoltageSample b;
    msg::RcSample r;
    msg::FlightStateSample f;
    msg::ControlOutputSample c;
    while (attitude.try_pop(a) || imu.try_pop(i) || height.try_pop(h) || battery.try_pop(b) || rc.try_pop(r) ||
           flight.try_pop(f) || ctrl.try_pop(c)) {
    }
  }
  bool wait_for(const std::function<bool(const AsctecLinkStatus&)>& pred, int timeout_ms = 5000) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < end) {
      if (pred(drv->status())) return true;
      drain();
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return pred(drv->status());
  }
  bool wait_frames(std::uint64_t more) {
    const std::uint64_t target = drv->status().frames + more;
    return wait_for([&](const AsctecLinkStatus& s) { return s.frames >= target; });
  }
  ~Rig() {
    if (drv) drv->stop();
    emu.stop();
  }
};

template <typename T>
bool pop_within(hal::SpscRing<T>& ring, T& out, int ms = 3000) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(ms);
  while (std::chrono::steady_clock::now() < end) {
    if (ring.try_pop(out)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return false;
}
}  // namespace

TEST_CASE("the link polls the LL and publishes every sample in SI and the body frame") {
  Rig rig;
  rig.start();
  msg::AttitudeSample a;
  msg::ImuSample i;
  msg::HeightSample h;
  msg::BatteryVoltageSample b;
  msg::RcSample r;
  msg::FlightStateSample f;
  REQUIRE(pop_within(rig.attitude, a));
  const hal::TimeNs t_after = rig.clock.now();
  CHECK(a.t_ns <= t_after);
  CHECK(a.t_ns > t_after - hal::kNsPerS);
  CHECK(a.roll_rad == Approx(3 * kDeg).margin(1e-5));
  CHECK(a.pitch_rad == Approx(-4 * kDeg).margin(1e-5));
  CHECK(a.yaw_rad == Approx(30 * kDeg).margin(1e-5));
  REQUIRE(pop_within(rig.imu, i));
  CHECK(i.gyro_rad_s[0] == Approx(0.1).margin(3e-4));  // one unit is 0.0154 deg/s
  CHECK(i.gyro_rad_s[1] == Approx(-0.2).margin(3e-4));
  CHECK(i.gyro_rad_s[2] == Approx(0.3).margin(3e-4));
  CHECK(i.acc_m_s2[0] == Approx(0.5).margin(2e-3));
  CHECK(i.acc_m_s2[1] == Approx(-0.25).margin(2e-3));
  CHECK(i.acc_m_s2[2] == Approx(9.7).margin(2e-3));
  REQUIRE(pop_within(rig.height, h));
  CHECK(h.height_m == Approx(1.234).margin(1e-3));
  CHECK(h.climb_rate_m_s == Approx(0.25).margin(1e-3));
  REQUIRE(pop_within(rig.battery, b));
  CHECK(b.voltage_v == Approx(11.5).margin(1e-3));
  REQUIRE(pop_within(rig.flight, f));
  CHECK(f.flying);
  CHECK(f.motors_on);
  REQUIRE(pop_within(rig.rc, r));
  CHECK(r.serial_enabled);
  // Successive attitude samples are stamped in order.
  msg::AttitudeSample a2;
  REQUIRE(pop_within(rig.attitude, a2));
  CHECK(a2.t_ns > a.t_ns);
  const AsctecLinkStatus st = rig.drv->status();
  CHECK(st.state == AsctecLinkState::alive);
  CHECK(st.serial_enabled);
  for (const std::uint32_t e : st.codec_errors) CHECK(e == 0u);
  CHECK(st.fault(AsctecFault::bad_payload) == 0u);
}

TEST_CASE("commands reach the LL in device units and their acknowledgements are matched") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_frames(3));
  AttitudeCommand c;
  c.roll_rad = 0.1;
  c.pitch_rad = 0.2;
  c.yaw_rate_rad_s = -0.5;
  c.thrust = 0.6;
  for (int k = 0; k < 3; ++k) {
    REQUIRE(rig.drv->send_command(c));
    const std::uint64_t want = static_cast<std::uint64_t>(k + 1);
    REQUIRE(rig.wait_for([&](const AsctecLinkStatus& s) { return s.acks >= want; }));
  }
  const CtrlInput expect = to_ctrl_input(c, kTestScale);
  const auto got = rig.emu.last_command();
  CHECK(got.pitch == expect.pitch);
  CHECK(got.pitch > 0);  // nose-down command: positive on the wire
  CHECK(got.roll == expect.roll);
  CHECK(got.yaw == expect.yaw);
  CHECK(got.roll < 0);  // the LL's roll is opposite to ours
  CHECK(got.yaw < 0);   // a clockwise rate (negative) keeps its sign
  CHECK(got.thrust == expect.thrust);
  CHECK(got.ctrl == 0x0F);
  const AsctecLinkStatus st = rig.drv->status();
  CHECK(st.commands_sent == 3u);
  CHECK(st.last_ack_byte == AsctecEmulator::kAckByte);
  CHECK(st.fault(AsctecFault::ack_timeout) == 0u);
  CHECK(rig.emu.commands_rejected() == 0u);
}

TEST_CASE("the emergency stop reaches the LL and its motors stop") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_frames(3));
  rig.drv->emergency_stop();
  REQUIRE(rig.wait_for([&](const AsctecLinkStatus&) { return rig.emu.emergency_stops() >= 1; }));
  CHECK_FALSE(rig.emu.motors_on());
  rig.drain();
  msg::FlightStateSample f;
  REQUIRE(pop_within(rig.flight, f));
  if (f.motors_on) REQUIRE(pop_within(rig.flight, f));  // one may have been on its way
  CHECK_FALSE(f.motors_on);
  CHECK(rig.wait_for([](const AsctecLinkStatus& s) { return s.emergency_stops == 3u; }));
}

TEST_CASE("a serial switch turned off is reported and commands go unacknowledged") {
  Rig rig;
  rig.emu.set_serial_switch(false);
  rig.start();
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.rc_seen && !s.serial_enabled; }));
  CHECK(rig.drv->status().fault(AsctecFault::serial_disabled) == 1u);
  REQUIRE(rig.drv->send_command(AttitudeCommand{}));
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.fault(AsctecFault::ack_timeout) >= 1; }));
  CHECK(rig.drv->status().fault(AsctecFault::commands_refused) == 1u);
  CHECK(rig.emu.commands_ignored() == 1u);
  // The pilot hands over.
  rig.emu.set_serial_switch(true);
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.serial_enabled; }));
  REQUIRE(rig.drv->send_command(AttitudeCommand{}));
  CHECK(rig.wait_for([](const AsctecLinkStatus& s) { return s.acks >= 1; }));
}

TEST_CASE("CRC errors are counted and the link stays up") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_frames(3));
  rig.emu.corrupt_crcs(4);
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.codec_error(AsctecError::bad_crc) >= 4; }));
  CHECK(rig.wait_frames(5));
  const AsctecLinkStatus st = rig.drv->status();
  CHECK(st.fault(AsctecFault::link_dead) == 0u);
  CHECK(st.connects == 1u);
}

TEST_CASE("truncated frames and garbage are rejected by reason and decoding resumes") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_frames(3));
  rig.emu.truncate_frames(2);
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) {
    return s.codec_error(AsctecError::bad_trailer) + s.codec_error(AsctecError::bad_crc) >= 2;  // one each
  }));
  // Decoding has resumed past both; garbage glued to a bad frame would only
  // count with it, so it comes after a good frame.
  REQUIRE(rig.wait_frames(2));
  rig.emu.inject_garbage(50);
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.codec_error(AsctecError::garbage) >= 1; }));
  CHECK(rig.wait_frames(5));
  CHECK(rig.drv->status().state == AsctecLinkState::alive);
}

TEST_CASE("a silent LL is a dead link, reported, and alive again when it answers") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_frames(3));
  rig.emu.stall_for(1000 * hal::kNsPerMs);
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.state == AsctecLinkState::dead; }));
  CHECK(rig.drv->status().fault(AsctecFault::link_dead) == 1u);
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.state == AsctecLinkState::alive; }));
  CHECK(rig.drv->status().connects == 1u);  // polling on, no reopen needed
}

TEST_CASE("a port that vanishes is reopened when it comes back") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_frames(3));
  rig.emu.disconnect_for(300 * hal::kNsPerMs);
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.fault(AsctecFault::disconnected) >= 1; }));
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.connects >= 2; }));
  CHECK(rig.wait_frames(5));
  CHECK(rig.drv->status().fault(AsctecFault::open_failed) >= 1u);
  CHECK(rig.emu.power_ups() == 2u);
}

TEST_CASE("wrong replies are counted as short payloads and unknown packets") {
  Rig rig;
  AsctecLinkConfig c;
  c.slow_divider = 1;  // LL_STATUS on every poll
  rig.start(c);
  REQUIRE(rig.wait_frames(3));
  rig.emu.wrong_replies(2);
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) {
    return s.fault(AsctecFault::bad_payload) >= 2 && s.fault(AsctecFault::unknown_packet) >= 2;
  }));
}

TEST_CASE("a lost acknowledgement is an ack timeout") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_frames(3));
  rig.emu.drop_acks(1);
  REQUIRE(rig.drv->send_command(AttitudeCommand{}));
  REQUIRE(rig.wait_for([](const AsctecLinkStatus& s) { return s.fault(AsctecFault::ack_timeout) >= 1; }));
  REQUIRE(rig.drv->send_command(AttitudeCommand{}));
  CHECK(rig.wait_for([](const AsctecLinkStatus& s) { return s.acks >= 1; }));
  CHECK(rig.emu.commands_accepted() == 2u);
}

TEST_CASE("the link thread stops within 100 ms") {
  Rig rig;
  rig.start();
  REQUIRE(rig.wait_frames(3));
  const auto t0 = std::chrono::steady_clock::now();
  rig.drv->stop();
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::milliseconds(100));
  CHECK(rig.drv->status().state == AsctecLinkState::stopped);
}

#pragma once
// AsctecLink and the LL emulator in lockstep on a virtual clock, no thread:
// each tick advances the clock by kTick, steps the emulator, then the link
// (step(0): a zero read timeout), then takes the published samples. The
// in-process line runs at the link's baud rate, so frames take their time
// on the wire.
//
// 115200 baud, not the vehicle's 57600: at 57600 (5760 B/s) the default poll
// set (IMU_CALCDATA, 103 bytes, at 50 Hz and the slow set every 5th poll)
// asks for about 6130 B/s, so the line backs up; that is a finding about the
// configuration, not what these tests are about.
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <vector>

#include "drivers/asctec/asctec_link.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"
#include "hal/sim/serial/serial_link.hpp"
#include "hal/virtual_clock.hpp"

namespace asctec_lockstep {

inline constexpr hal::TimeNs kTick = hal::kNsPerMs;
inline constexpr hal::TimeNs kStart = 20 * hal::kNsPerS;
inline constexpr const char* kPath = "/dev/sim/asctec";
inline constexpr std::uint32_t kBaud = 115200;

// The vehicle the emulator reports at time t: a slow climb and a roll sway.
inline hal::sim::AsctecVehicleState vehicle_at(hal::TimeNs t) {
  const double s = static_cast<double>(t - kStart) * 1e-9;
  hal::sim::AsctecVehicleState v;
  v.roll_rad = 0.1 * std::sin(2.0 * s);
  v.height_m = 1.0 + 0.5 * s;
  v.climb_rate_m_s = 0.5;
  v.battery_v = 12.0 - 0.01 * s;
  v.flying = true;
  return v;
}

struct Sample {
  hal::TimeNs t_ns = 0;
  double height_m = 0.0;
  double roll_rad = 0.0;
  bool operator==(const Sample&) const = default;
};

inline drivers::asctec::AsctecLinkConfig link_config() {
  drivers::asctec::AsctecLinkConfig c;  // the link's timeouts
  c.path = kPath;
  c.baud = kBaud;
  // The rates these tests were written for (on the faster line, kBaud): IMU at
  // 50 Hz, the slow set every 5th poll.
  c.poll_rate_hz = 50.0;
  c.slow_divider = 5;
  return c;
}

struct Lockstep {
  hal::VirtualClock clock{kStart};
  hal::sim::SerialLink link{clock, kPath, kBaud};
  hal::SpscRing<msg::AttitudeSample> attitude{64};
  hal::SpscRing<msg::ImuSample> imu{64};
  hal::SpscRing<msg::HeightSample> height{64};
  hal::SpscRing<msg::BatteryVoltageSample> battery{64};
  std::vector<hal::TimeNs> answered;  // when the emulator read the vehicle state (one per poll answered)
  hal::sim::AsctecEmulator emu{"", [this](hal::TimeNs t) {
                                 answered.push_back(t);
                                 return vehicle_at(t);
                               }};
  drivers::asctec::AsctecLink drv{link.host(), clock, link_config(),
                                  drivers::asctec::AsctecSinks{&attitude, &imu, &height, &battery}};
  std::vector<Sample> heights;  // height sample with the attitude of the same frame
  std::uint64_t imu_samples = 0;
  std::uint64_t battery_samples = 0;
  std::uint64_t ticks = 0;
  hal::TimeNs command_period = 0;  // > 0: the control loop sends a command this often
  hal::TimeNs next_command = 0;
  std::uint64_t commands = 0;

  Lockstep() {
    REQUIRE(emu.attach(link.device(), clock.now()) == 0);
    answered.reserve(1 << 16);
    heights.reserve(1 << 16);
  }
  void advance() {
    clock.advance_by(kTick);
    ++ticks;
    emu.step(clock.now());
    if (command_period > 0 && clock.now() >= next_command) {
      next_command = clock.now() + command_period;
      drivers::asctec::AttitudeCommand c;
      c.roll_rad = 0.01 * static_cast<double>(commands % 7);
      c.thrust = 0.5;
      drv.send_command(c);
      ++commands;
    }
  }
  void collect() {
    msg::AttitudeSample a;
    msg::ImuSample i;
    msg::HeightSample h;
    msg::BatteryVoltageSample b;
    while (height.try_pop(h)) {
      REQUIRE(attitude.try_pop(a));  // one IMU_CALCDATA frame gives both
      CHECK(a.t_ns == h.t_ns);
      heights.push_back(Sample{h.t_ns, h.height_m, a.roll_rad});
    }
    while (imu.try_pop(i)) ++imu_samples;
    while (battery.try_pop(b)) ++battery_samples;
  }
  void tick() {
    advance();
    drv.step(0);
    collect();
  }
  void run_for(hal::TimeNs d) {
    const hal::TimeNs end = clock.now() + d;
    while (clock.now() < end) tick();
  }
};

}  // namespace asctec_lockstep

#pragma once
// An AscTec low-level processor (ARM7) on the master side of a pseudo-terminal:
// it answers ">*>p" polls with the requested packets (LL_STATUS, IMU_RAWDATA,
// IMU_CALCDATA, RC_DATA, CTRL_OUT) built from a source of vehicle states,
// takes ">*>di" CTRL_INPUT commands (acknowledged with ">a" x "a<" when the
// R/C channel-5 switch enables the serial interface and the checksum holds)
// and ">*>me" emergency stops; with faults on demand.
//
// Its own implementation of the protocol (not the driver's codec), so round
// trips check the codec against a second reading of the specification.
//
// Two ways to run it, one device logic: start()/stop() on a pseudo-terminal
// with its own thread on real time (the vehicle's path), or attach() to a
// DeviceSerial (hal/sim/serial/serial_link.hpp) and step(now) from a
// simulation loop on a virtual clock: no thread, no wait, deterministic.
#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <utility>

#include "hal/sim/emulators/serial_device_emulator.hpp"
#include "hal/time.hpp"

namespace hal::sim {

// The vehicle as the emulator reports it, in the project's frames (body x
// forward, y left, z up; R = Rz Ry Rx), SI units.
struct AsctecVehicleState {
  double roll_rad = 0.0;
  double pitch_rad = 0.0;
  double yaw_rad = 0.0;
  std::array<double, 3> gyro_rad_s{};
  std::array<double, 3> acc_m_s2{0.0, 0.0, 9.80665};  // specific force
  double height_m = 0.0;
  double climb_rate_m_s = 0.0;
  double battery_v = 11.1;
  bool flying = false;
  std::array<std::uint16_t, 8> rc_in{2047, 2047, 0, 2047, 4095, 0, 0, 0};  // channel 5 high: serial enabled
  // LL_STATUS's motors: -1 the emulator's own (on until an emergency stop),
  // 0 or 1 the source's (a simulated vehicle whose motors start by the sticks).
  int motors_on = -1;
};
using AsctecStateSource = std::function<AsctecVehicleState(TimeNs now)>;
struct AsctecReceivedCommand;
// Every CTRL_INPUT the LL accepts (checksum good, serial switch on), at the
// time it was read: how a simulated vehicle receives the commands.
using AsctecCommandSink = std::function<void(const AsctecReceivedCommand&, TimeNs now)>;

// The last CTRL_INPUT the emulated LL accepted, in device units.
struct AsctecReceivedCommand {
  std::int16_t pitch = 0, roll = 0, yaw = 0, thrust = 0, ctrl = 0;
};

class AsctecEmulator final : public SerialDeviceEmulator {
 public:
  static constexpr std::uint8_t kAckByte = 'i';  // what this LL acknowledges a CTRL_INPUT with

  AsctecEmulator(std::string link_path, AsctecStateSource source);
  ~AsctecEmulator();
  AsctecEmulator(const AsctecEmulator&) = delete;
  AsctecEmulator& operator=(const AsctecEmulator&) = delete;

  // start()/stop(), attach()/step(), path(), stall_for() (deaf and mute:
  // what the host sends meanwhile is lost), disconnect_for() (hang up, come
  // back powered up) and power_ups(): SerialDeviceEmulator.

  // --- faults on demand ---
  void corrupt_crcs(int frames) noexcept { corrupt_.fetch_add(frames); }
  // Until set back to 0: each frame's CRC broken with this probability (0..1).
  void corrupt_fraction(double p) noexcept {
    corrupt_ppm_.store(static_cast<std::uint32_t>((p < 0 ? 0 : p > 1 ? 1 : p) * 1e6));
  }
  void truncate_frames(int frames) noexcept { truncate_.fetch_add(frames); }  // cut, rest lost
  void inject_garbage(int bytes) noexcept { garbage_.fetch_add(bytes); }      // before the next reply
  void set_serial_switch(bool enabled) noexcept { serial_switch_.store(enabled ? 1 : 0); }
  void wrong_replies(int n) noexcept { wrong_.fetch_add(n); }  // LL_STATUS answered short / unknown packet
  void drop_acks(int n) noexcept { drop_acks_.fetch_add(n); }
  // Before start()/attach(): where accepted commands go (none by default).
  void set_command_sink(AsctecCommandSink sink) { sink_ = std::move(sink); }

  // --- what happened ---
  std::uint64_t polls() const noexcept { return polls_.load(); }
  std::uint64_t commands_accepted() const noexcept { return accepted_.load(); }
  std::uint64_t commands_rejected() const noexcept { return rejected_.load(); }  // bad checksum
  std::uint64_t commands_ignored() const noexcept { return ignored_.load(); }    // serial switch off
  std::uint64_t emergency_stops() const noexcept { return estops_.load(); }
  std::uint64_t frames_corrupted() const noexcept { return corrupted_.load(); }  // CRCs broken on purpose
  bool motors_on() const noexcept { return motors_on_.load(); }
  AsctecReceivedCommand last_command() const;

 private:
  void power_up(TimeNs now) override;
  void serve(TimeNs wait) override;
  void on_byte(std::uint8_t b, TimeNs now);
  void answer_poll(std::uint16_t mask, TimeNs now);
  void on_ctrl_input(const std::uint8_t* p, TimeNs now);
  void append_frame(std::string& out, std::uint8_t desc, const std::uint8_t* payload, std::size_t n);

  AsctecStateSource source_;
  AsctecCommandSink sink_;

  // Host-command parser (device thread).
  std::array<std::uint8_t, 32> cmd_{};
  std::size_t cmd_len_ = 0;
  std::uint8_t ll_checksum_errors_ = 0;
  TimeNs boot_ = 0;
  std::uint32_t rng_ = 0xC0FFEEu;

  std::atomic<int> corrupt_{0};
  std::atomic<std::uint32_t> corrupt_ppm_{0};
  std::uint32_t corrupt_rng_ = 0x5EEDu;
  std::atomic<std::uint64_t> corrupted_{0};
  std::atomic<int> truncate_{0};
  std::atomic<int> garbage_{0};
  std::atomic<int> wrong_{0};
  std::atomic<int> drop_acks_{0};
  std::atomic<int> serial_switch_{-1};  // -1: as the source says
  std::atomic<std::uint64_t> polls_{0};
  std::atomic<std::uint64_t> accepted_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> ignored_{0};
  std::atomic<std::uint64_t> estops_{0};
  std::atomic<bool> motors_on_{true};
  std::atomic<bool> serial_enabled_now_{true};
  mutable std::mutex command_mutex_;
  AsctecReceivedCommand last_command_;
};

}  // namespace hal::sim

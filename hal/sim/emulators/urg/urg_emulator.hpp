#pragma once
// A Hokuyo URG-04LX-UG01 on the master side of a pseudo-terminal: it answers
// SCIP 2.0 byte for byte (SCIP2.0, VV, PP, II, BM, QT, RS, TM, MD/MS, GD/GS)
// and streams scans every 100 ms from a source of ranges, with faults on
// demand. The driver under test opens path() like the real device's tty.
//
// Two ways to run it, one device logic: start()/stop() on a pseudo-terminal
// with its own thread on real time (the vehicle's path, for the threaded
// driver tests and the flight image's end-to-end test), or attach() to a
// DeviceSerial (hal/sim/serial/serial_link.hpp) and step(now) from a
// simulation loop on a virtual clock: no thread, no wait, deterministic.
//
// This is its own SCIP implementation (not the driver's codec), so a round
// trip through it checks the codec against a second reading of the spec.
#include <atomic>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <vector>

#include "hal/sim/emulators/serial_device_emulator.hpp"
#include "hal/time.hpp"

namespace hal::sim {

struct UrgEmulatorConfig {
  std::string link_path;  // stable path of the device (a symlink to the pty slave)
  std::string model = "URG-04LX-UG01(Simple-URG)(Hokuyo Automatic Co.,Ltd.)";
  std::string serial = "H0912345";
  int dmin = 20;
  int dmax = 5600;
  int ares = 1024;
  int amin = 44;
  int amax = 725;
  int afrt = 384;
  int scan_rpm = 600;
  bool boots_in_scip11 = false;      // answer only "SCIP2.0" until switched
  std::uint32_t clock_start_ms = 0;  // sensor clock at power-up (24 bits)
  double clock_drift_ppm = 0.0;      // sensor clock runs this much fast
};

// Fills the 769 values (steps 0..768) of scan number index: millimetres or
// error codes < 20.
using UrgScanSource = std::function<void(std::uint64_t index, std::uint16_t* values, std::size_t steps)>;

class UrgEmulator final : public SerialDeviceEmulator {
 public:
  static constexpr std::size_t kSteps = 769;

  UrgEmulator(UrgEmulatorConfig config, UrgScanSource source);
  ~UrgEmulator();
  UrgEmulator(const UrgEmulator&) = delete;
  UrgEmulator& operator=(const UrgEmulator&) = delete;

  // start()/stop(), attach()/step(), path(), stall_for() (neither reads nor
  // writes: what the host sends waits in the line), disconnect_for() (hangs
  // up, comes back power-cycled) and power_ups(): SerialDeviceEmulator.

  // --- faults on demand (any thread) ---
  void corrupt_sums(int lines) noexcept { corrupt_lines_.fetch_add(lines); }   // next data lines get a wrong sum
  void truncate_scans(int scans) noexcept { truncate_scans_.fetch_add(scans); } // cut mid-line, rest lost
  void inject_garbage(int bytes) noexcept { garbage_bytes_.fetch_add(bytes); }  // before the next scan
  void set_laser_malfunction(bool on) noexcept { laser_broken_.store(on); }
  void set_wrong_parameters(bool on) noexcept { wrong_params_.store(on); }    // PP reports another device
  void wrong_replies(int replies) noexcept { wrong_replies_.fetch_add(replies); }  // echo of another command
  void hardware_error() noexcept { hardware_error_.store(true); }  // next scan: status 50, streaming stops

  // --- what happened ---
  std::uint64_t scans_sent() const noexcept { return scans_sent_.load(); }
  std::uint64_t commands() const noexcept { return commands_.load(); }
  bool streaming() const noexcept { return streaming_.load(); }
  // (sensor timestamp, host CLOCK_MONOTONIC time it was taken) of recent scans.
  std::vector<std::pair<std::uint32_t, TimeNs>> scan_times() const;

 private:
  void power_up(TimeNs now) override;
  void serve(TimeNs wait) override;
  void stall_ended(TimeNs now) override { next_scan_ = now; }
  void on_command(const std::string& cmd, TimeNs now);
  void reply(const std::string& echo, const std::string& status, const std::vector<std::string>& data_lines = {});
  void info_reply(const std::string& echo, const std::vector<std::pair<std::string, std::string>>& lines);
  void send_scan(TimeNs now);
  std::uint32_t sensor_ms(TimeNs now) const;

  UrgEmulatorConfig config_;
  UrgScanSource source_;

  // Device state (device thread only).
  bool scip2_ = true;
  bool laser_on_ = false;
  std::string stream_echo_;
  int stream_start_ = 0;
  int stream_end_ = 0;
  int stream_cluster_ = 1;
  int stream_remaining_ = 0;  // 0 = unlimited
  bool stream_two_char_ = false;
  TimeNs next_scan_ = 0;
  TimeNs boot_ = 0;
  std::uint64_t scan_index_ = 0;
  std::string line_;
  std::uint32_t rng_ = 0x1234567u;

  std::atomic<int> corrupt_lines_{0};
  std::atomic<int> truncate_scans_{0};
  std::atomic<int> garbage_bytes_{0};
  std::atomic<int> wrong_replies_{0};
  std::atomic<bool> laser_broken_{false};
  std::atomic<bool> wrong_params_{false};
  std::atomic<bool> hardware_error_{false};
  std::atomic<std::uint64_t> scans_sent_{0};
  std::atomic<std::uint64_t> commands_{0};
  std::atomic<bool> streaming_{false};
  mutable std::mutex times_mutex_;
  std::vector<std::pair<std::uint32_t, TimeNs>> times_;
};

}  // namespace hal::sim

#pragma once
// DroneCAN devices on a CAN bus for simulation and tests: a battery monitor
// (power.BatteryInfo, 1092) and a rangefinder (range_sensor.Measurement,
// 1050), each also sending its NodeStatus (341) at 1 Hz.
//
// They speak the wire format byte for byte with their own encoder (byte
// layouts written out per message, a table-driven CRC and a frexp-based half
// float), deliberately not the driver's codec, so a round trip through them
// checks the codec against a second implementation.
//
// Faults on demand, each applied to the next `count` message transfers:
// corrupted CRC, wrong toggle on a middle frame, a lost middle frame, a late
// last frame (held back beyond the receiver's transfer timeout), a repeated
// transfer id; and, until cleared, a stall (silence) or a disconnect (the
// endpoint closes).
#include <array>
#include <cstdint>
#include <functional>
#include <string>

#include "hal/can_bus.hpp"
#include "hal/clock.hpp"

namespace hal::sim::emulators::dronecan {

// Encoding helpers of the emulators (independent of drivers/dronecan).
std::uint16_t crc16_ccitt_false_table(const std::uint8_t* data, std::size_t n, std::uint16_t crc);
std::uint16_t half_from_float_frexp(float v);

enum class Fault : std::uint8_t { corrupt_crc, wrong_toggle, lose_frame, late_frame, repeat_transfer_id };

struct EmulatorCounters {
  std::uint64_t transfers = 0;
  std::uint64_t frames = 0;
  std::uint64_t faults_applied = 0;
  std::uint64_t send_errors = 0;
};

class DronecanDeviceEmulator {
 public:
  DronecanDeviceEmulator(CanBus& bus, Clock& clock, std::string interface_name, std::uint8_t node_id,
                         std::uint16_t data_type_id, std::uint64_t signature, TimeNs message_period,
                         std::uint8_t priority);
  virtual ~DronecanDeviceEmulator() = default;

  // Sends whatever is due at clock.now(): NodeStatus each second, the message
  // each period, a held-back late frame. Opens the bus on the first call.
  void step();

  void inject(Fault f, int count = 1);
  void set_stalled(bool on) { stalled_ = on; }
  void set_disconnected(bool on);
  void set_late_by(TimeNs d) { late_by_ = d; }
  void set_node_health(std::uint8_t health) { health_ = health & 3u; }
  const EmulatorCounters& counters() const noexcept { return counters_; }
  std::uint8_t node_id() const noexcept { return node_id_; }

 protected:
  // The message payload at time now; returns its length.
  virtual std::size_t payload(TimeNs now, std::uint8_t* out) = 0;

 private:
  void send_transfer(std::uint16_t dtid, std::uint64_t sig, const std::uint8_t* p, std::size_t n,
                     std::uint8_t& tid, bool faults);
  void send_frame(const CanFrame& f);

  CanBus& bus_;
  Clock& clock_;
  std::string ifname_;
  std::uint8_t node_id_;
  std::uint16_t dtid_;
  std::uint64_t signature_;
  TimeNs period_;
  std::uint8_t priority_;
  bool started_ = false;
  TimeNs t0_ = 0;
  TimeNs next_status_ = 0;
  TimeNs next_message_ = 0;
  std::uint8_t status_tid_ = 0;
  std::uint8_t message_tid_ = 0;
  std::uint8_t health_ = 0;
  bool stalled_ = false;
  bool disconnected_ = false;
  TimeNs late_by_ = 2 * kNsPerS;
  std::array<int, 5> pending_faults_{};
  bool has_late_ = false;
  CanFrame late_frame_;
  TimeNs late_due_ = 0;
  EmulatorCounters counters_;
};

struct BatteryState {
  float voltage = 16.0f;      // [V]
  float current = 5.0f;       // [A]
  float temperature = 298.15f;  // [K]
  float remaining_wh = 40.0f;
  float full_wh = 50.0f;
  std::uint8_t state_of_charge_pct = 80;
  std::uint8_t state_of_health_pct = 127;
  std::uint16_t status_flags = 0;
  std::uint8_t battery_id = 0;
  std::uint32_t model_instance_id = 1;
  std::string model_name = "PelicanLiPo";
};

class BatteryEmulator final : public DronecanDeviceEmulator {
 public:
  using Source = std::function<BatteryState(TimeNs)>;
  BatteryEmulator(CanBus& bus, Clock& clock, std::string interface_name, std::uint8_t node_id, Source source,
                  TimeNs period = 100 * kNsPerMs);

 protected:
  std::size_t payload(TimeNs now, std::uint8_t* out) override;

 private:
  Source source_;
};

struct RangeState {
  float range = 1.0f;            // [m]
  std::uint8_t reading_type = 1; // 1 valid, 2 too close, 3 too far
  std::uint8_t sensor_type = 2;  // lidar
  float field_of_view = 0.05f;   // [rad]
  std::uint8_t sensor_id = 0;
  std::uint64_t timestamp_us = 0;
};

class RangefinderEmulator final : public DronecanDeviceEmulator {
 public:
  using Source = std::function<RangeState(TimeNs)>;
  RangefinderEmulator(CanBus& bus, Clock& clock, std::string interface_name, std::uint8_t node_id, Source source,
                      TimeNs period = 50 * kNsPerMs);

 protected:
  std::size_t payload(TimeNs now, std::uint8_t* out) override;

 private:
  Source source_;
};

}  // namespace hal::sim::emulators::dronecan

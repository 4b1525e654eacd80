#pragma once
// What the sensors on the CAN bus report, as drivers/dronecan's node hands it
// to the rest of the software: plain values in SI units, each with the time it
// was measured (the receive time of the first frame of its transfer, monotonic ns).
#include <cstdint>

#include "hal/time.hpp"

namespace msg {

// A smart battery's report (DroneCAN uavcan.equipment.power.BatteryInfo).
struct BatteryInfoSample {
  hal::TimeNs time = 0;
  std::uint8_t source_node = 0;
  std::uint8_t battery_id = 0;
  float voltage = 0.0f;                 // [V]
  float current = 0.0f;                 // [A], positive when discharging
  float temperature = 0.0f;             // [K]
  float remaining_capacity_wh = 0.0f;   // [Wh]
  float full_charge_capacity_wh = 0.0f; // [Wh]
  std::uint8_t state_of_charge_pct = 0;
  std::uint8_t state_of_health_pct = 127;  // 127: unknown
  std::uint16_t status_flags = 0;
};

enum class RangeValidity : std::uint8_t { undefined = 0, valid = 1, too_close = 2, too_far = 3 };

// A rangefinder's measurement (uavcan.equipment.range_sensor.Measurement).
struct RangeSample {
  hal::TimeNs time = 0;
  std::uint8_t source_node = 0;
  std::uint8_t sensor_id = 0;
  float range = 0.0f;          // [m]; meaningful only when validity == valid
  RangeValidity validity = RangeValidity::undefined;
  float field_of_view = 0.0f;  // [rad]
  std::uint8_t sensor_type = 0;  // 1 sonar, 2 lidar, 3 radar
  std::uint64_t sensor_timestamp_us = 0;  // the sender's own clock (0: unknown)
  bool valid() const noexcept { return validity == RangeValidity::valid; }
};

}  // namespace msg

#pragma once
// What the low-level autopilot (the AscTec LL processor) tells the flight
// software, in SI units and the project's frames (DESIGN.md: body x forward,
// y left, z up; attitude roll, pitch, yaw with R = Rz(yaw) Ry(pitch) Rx(roll)).
// Plain structs: drivers/asctec's AsctecLink publishes them into
// hal::SpscRing's, the estimation loop takes them. Each carries t_ns, the host
// time the LL measured it.
#include <array>
#include <cstdint>

#include "hal/time.hpp"

namespace msg {

struct AttitudeSample {
  hal::TimeNs t_ns = 0;
  double roll_rad = 0.0;   // positive: right side down (rotation about x, forward)
  double pitch_rad = 0.0;  // positive: nose DOWN (rotation about y, which points left)
  double yaw_rad = 0.0;    // positive: counter-clockwise seen from above; (-pi, pi]
};

struct ImuSample {
  hal::TimeNs t_ns = 0;
  std::array<double, 3> gyro_rad_s{};  // body rates about x, y, z
  std::array<double, 3> acc_m_s2{};    // specific force: at rest and level, z = +9.81
};

struct HeightSample {
  hal::TimeNs t_ns = 0;
  double height_m = 0.0;       // pressure height, up positive
  double climb_rate_m_s = 0.0;  // up positive
};

// The LL's own battery voltage readings.
struct BatteryVoltageSample {
  hal::TimeNs t_ns = 0;
  double voltage_v = 0.0;
  double voltage2_v = 0.0;
};

struct RcSample {
  hal::TimeNs t_ns = 0;
  std::array<std::uint16_t, 8> channels_in{};  // 0..4095 as the LL reports them
  std::array<std::uint16_t, 8> channels_out{};
  std::uint8_t lock = 0;      // R/C link state as the LL reports it
  bool serial_enabled = false;  // channel 5 switch lets the serial interface command
};

struct FlightStateSample {
  hal::TimeNs t_ns = 0;
  bool flying = false;
  bool motors_on = false;
  bool compass_enabled = false;
  std::uint8_t command_checksum_errors = 0;  // CTRL_INPUTs the LL rejected (its counter)
  std::int16_t flight_mode = 0;
  std::int16_t status = 0;
  std::int16_t cpu_cycles_per_s = 0;  // the LL controller's main-loop rate (about 1000: it keeps up)
  std::int16_t up_time_s = 0;
};

// CTRL_OUT: what the LL's controller commands (device units, undocumented scale).
struct ControlOutputSample {
  hal::TimeNs t_ns = 0;
  std::int32_t nick = 0;
  std::int32_t roll = 0;
  std::int32_t yaw = 0;
  std::int32_t thrust = 0;
};

// IMU_RAWDATA: the sensors as the LL reads them (device units and axes).
struct ImuRawSample {
  hal::TimeNs t_ns = 0;
  std::int32_t pressure = 0;
  std::array<std::int16_t, 3> gyro{};  // device units and axes
  std::array<std::int16_t, 3> mag{};
  std::array<std::int16_t, 3> acc{};
  std::uint16_t temp_gyro = 0;
  std::uint32_t temp_adc = 0;
};

}  // namespace msg

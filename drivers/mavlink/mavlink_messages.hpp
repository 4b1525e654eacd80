#pragma once
// The MAVLink messages the vehicle's endpoint uses, as plain structs, with
// pack/unpack and encode/decode over mavlink_codec.hpp. No heap, never throws.
//
// Facts, not code: each struct's fields (names, types, units and enums in
// the comments), their wire order (sorted by element size, stable, then the
// extension fields in the order of the definition) and CRC_EXTRA come from
// the public message definitions minimal.xml and common.xml (as shipped in
// mavlink/c_library_v2 at 7e16bc08f14a4f8bfab474de831013a6455ee3da); every
// CRC_EXTRA, min and max length was checked against that library's table,
// and tests/drivers/mavlink/ checks frames against frames the library wrote.
//
// A struct's fields() lists every field in wire order; pack() and unpack()
// walk it. Arrays are std::array (char arrays are not NUL-terminated when full).
#include <array>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <type_traits>

#include "drivers/mavlink/mavlink_codec.hpp"

namespace drivers::mavlink {

static_assert(std::numeric_limits<float>::is_iec559 && sizeof(float) == 4 && sizeof(double) == 8);

// HEARTBEAT (#0, minimal.xml)
struct Heartbeat {
  static constexpr std::uint32_t kId = 0;
  static constexpr std::uint8_t kCrcExtra = 50;
  static constexpr std::uint8_t kMinLength = 9;
  static constexpr std::uint8_t kMaxLength = 9;
  static constexpr const char* kName = "HEARTBEAT";
  std::uint32_t custom_mode{};
  std::uint8_t type{};  // MAV_TYPE
  std::uint8_t autopilot{};  // MAV_AUTOPILOT
  std::uint8_t base_mode{};  // MAV_MODE_FLAG
  std::uint8_t system_status{};  // MAV_STATE
  std::uint8_t mavlink_version{3};  // the protocol version: 3 (MAVLink 1 and 2), as c_library_v2 sets it
  bool operator==(const Heartbeat&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 6> kFieldNames = {
      "custom_mode", "type", "autopilot", "base_mode", "system_status", "mavlink_version"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.custom_mode);
    f(m.type);
    f(m.autopilot);
    f(m.base_mode);
    f(m.system_status);
    f(m.mavlink_version);
  }
};

// SYS_STATUS (#1, common.xml)
struct SysStatus {
  static constexpr std::uint32_t kId = 1;
  static constexpr std::uint8_t kCrcExtra = 124;
  static constexpr std::uint8_t kMinLength = 31;
  static constexpr std::uint8_t kMaxLength = 43;
  static constexpr const char* kName = "SYS_STATUS";
  std::uint32_t onboard_control_sensors_present{};  // MAV_SYS_STATUS_SENSOR
  std::uint32_t onboard_control_sensors_enabled{};  // MAV_SYS_STATUS_SENSOR
  std::uint32_t onboard_control_sensors_health{};  // MAV_SYS_STATUS_SENSOR
  std::uint16_t load{};  // d%
  std::uint16_t voltage_battery{};  // mV
  std::int16_t current_battery{};  // cA
  std::uint16_t drop_rate_comm{};  // c%
  std::uint16_t errors_comm{};
  std::uint16_t errors_count1{};
  std::uint16_t errors_count2{};
  std::uint16_t errors_count3{};
  std::uint16_t errors_count4{};
  std::int8_t battery_remaining{};  // %
  std::uint32_t onboard_control_sensors_present_extended{};  // MAV_SYS_STATUS_SENSOR_EXTENDED, extension
  std::uint32_t onboard_control_sensors_enabled_extended{};  // MAV_SYS_STATUS_SENSOR_EXTENDED, extension
  std::uint32_t onboard_control_sensors_health_extended{};  // MAV_SYS_STATUS_SENSOR_EXTENDED, extension
  bool operator==(const SysStatus&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 16> kFieldNames = {
      "onboard_control_sensors_present", "onboard_control_sensors_enabled", "onboard_control_sensors_health",
      "load", "voltage_battery", "current_battery", "drop_rate_comm", "errors_comm", "errors_count1",
      "errors_count2", "errors_count3", "errors_count4", "battery_remaining",
      "onboard_control_sensors_present_extended", "onboard_control_sensors_enabled_extended",
      "onboard_control_sensors_health_extended"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.onboard_control_sensors_present);
    f(m.onboard_control_sensors_enabled);
    f(m.onboard_control_sensors_health);
    f(m.load);
    f(m.voltage_battery);
    f(m.current_battery);
    f(m.drop_rate_comm);
    f(m.errors_comm);
    f(m.errors_count1);
    f(m.errors_count2);
    f(m.errors_count3);
    f(m.errors_count4);
    f(m.battery_remaining);
    f(m.onboard_control_sensors_present_extended);
    f(m.onboard_control_sensors_enabled_extended);
    f(m.onboard_control_sensors_health_extended);
  }
};

// BATTERY_STATUS (#147, common.xml)
struct BatteryStatus {
  static constexpr std::uint32_t kId = 147;
  static constexpr std::uint8_t kCrcExtra = 154;
  static constexpr std::uint8_t kMinLength = 36;
  static constexpr std::uint8_t kMaxLength = 54;
  static constexpr const char* kName = "BATTERY_STATUS";
  std::int32_t current_consumed{};  // mAh
  std::int32_t energy_consumed{};  // hJ
  std::int16_t temperature{};  // cdegC
  std::array<std::uint16_t, 10> voltages{};  // mV
  std::int16_t current_battery{};  // cA
  std::uint8_t id{};
  std::uint8_t battery_function{};  // MAV_BATTERY_FUNCTION
  std::uint8_t type{};  // MAV_BATTERY_TYPE
  std::int8_t battery_remaining{};  // %
  std::int32_t time_remaining{};  // s, extension
  std::uint8_t charge_state{};  // MAV_BATTERY_CHARGE_STATE, extension
  std::array<std::uint16_t, 4> voltages_ext{};  // mV, extension
  std::uint8_t mode{};  // MAV_BATTERY_MODE, extension
  std::uint32_t fault_bitmask{};  // MAV_BATTERY_FAULT, extension
  bool operator==(const BatteryStatus&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 14> kFieldNames = {
      "current_consumed", "energy_consumed", "temperature", "voltages", "current_battery", "id", "battery_function",
      "type", "battery_remaining", "time_remaining", "charge_state", "voltages_ext", "mode", "fault_bitmask"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.current_consumed);
    f(m.energy_consumed);
    f(m.temperature);
    f(m.voltages);
    f(m.current_battery);
    f(m.id);
    f(m.battery_function);
    f(m.type);
    f(m.battery_remaining);
    f(m.time_remaining);
    f(m.charge_state);
    f(m.voltages_ext);
    f(m.mode);
    f(m.fault_bitmask);
  }
};

// ATTITUDE (#30, common.xml)
struct Attitude {
  static constexpr std::uint32_t kId = 30;
  static constexpr std::uint8_t kCrcExtra = 39;
  static constexpr std::uint8_t kMinLength = 28;
  static constexpr std::uint8_t kMaxLength = 28;
  static constexpr const char* kName = "ATTITUDE";
  std::uint32_t time_boot_ms{};  // ms
  float roll{};  // rad
  float pitch{};  // rad
  float yaw{};  // rad
  float rollspeed{};  // rad/s
  float pitchspeed{};  // rad/s
  float yawspeed{};  // rad/s
  bool operator==(const Attitude&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 7> kFieldNames = {
      "time_boot_ms", "roll", "pitch", "yaw", "rollspeed", "pitchspeed", "yawspeed"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.time_boot_ms);
    f(m.roll);
    f(m.pitch);
    f(m.yaw);
    f(m.rollspeed);
    f(m.pitchspeed);
    f(m.yawspeed);
  }
};

// LOCAL_POSITION_NED (#32, common.xml)
struct LocalPositionNed {
  static constexpr std::uint32_t kId = 32;
  static constexpr std::uint8_t kCrcExtra = 185;
  static constexpr std::uint8_t kMinLength = 28;
  static constexpr std::uint8_t kMaxLength = 28;
  static constexpr const char* kName = "LOCAL_POSITION_NED";
  std::uint32_t time_boot_ms{};  // ms
  float x{};  // m
  float y{};  // m
  float z{};  // m
  float vx{};  // m/s
  float vy{};  // m/s
  float vz{};  // m/s
  bool operator==(const LocalPositionNed&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 7> kFieldNames = {"time_boot_ms", "x", "y", "z", "vx", "vy", "vz"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.time_boot_ms);
    f(m.x);
    f(m.y);
    f(m.z);
    f(m.vx);
    f(m.vy);
    f(m.vz);
  }
};

// GPS_GLOBAL_ORIGIN (#49, common.xml)
struct GpsGlobalOrigin {
  static constexpr std::uint32_t kId = 49;
  static constexpr std::uint8_t kCrcExtra = 39;
  static constexpr std::uint8_t kMinLength = 12;
  static constexpr std::uint8_t kMaxLength = 20;
  static constexpr const char* kName = "GPS_GLOBAL_ORIGIN";
  std::int32_t latitude{};  // degE7
  std::int32_t longitude{};  // degE7
  std::int32_t altitude{};  // mm
  std::uint64_t time_usec{};  // us, extension
  bool operator==(const GpsGlobalOrigin&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 4> kFieldNames = {"latitude", "longitude", "altitude", "time_usec"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.latitude);
    f(m.longitude);
    f(m.altitude);
    f(m.time_usec);
  }
};

// HOME_POSITION (#242, common.xml)
struct HomePosition {
  static constexpr std::uint32_t kId = 242;
  static constexpr std::uint8_t kCrcExtra = 104;
  static constexpr std::uint8_t kMinLength = 52;
  static constexpr std::uint8_t kMaxLength = 60;
  static constexpr const char* kName = "HOME_POSITION";
  std::int32_t latitude{};  // degE7
  std::int32_t longitude{};  // degE7
  std::int32_t altitude{};  // mm
  float x{};  // m
  float y{};  // m
  float z{};  // m
  std::array<float, 4> q{};
  float approach_x{};  // m
  float approach_y{};  // m
  float approach_z{};  // m
  std::uint64_t time_usec{};  // us, extension
  bool operator==(const HomePosition&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 11> kFieldNames = {
      "latitude", "longitude", "altitude", "x", "y", "z", "q", "approach_x", "approach_y", "approach_z", "time_usec"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.latitude);
    f(m.longitude);
    f(m.altitude);
    f(m.x);
    f(m.y);
    f(m.z);
    f(m.q);
    f(m.approach_x);
    f(m.approach_y);
    f(m.approach_z);
    f(m.time_usec);
  }
};

// EXTENDED_SYS_STATE (#245, common.xml)
struct ExtendedSysState {
  static constexpr std::uint32_t kId = 245;
  static constexpr std::uint8_t kCrcExtra = 130;
  static constexpr std::uint8_t kMinLength = 2;
  static constexpr std::uint8_t kMaxLength = 2;
  static constexpr const char* kName = "EXTENDED_SYS_STATE";
  std::uint8_t vtol_state{};  // MAV_VTOL_STATE
  std::uint8_t landed_state{};  // MAV_LANDED_STATE
  bool operator==(const ExtendedSysState&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 2> kFieldNames = {"vtol_state", "landed_state"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.vtol_state);
    f(m.landed_state);
  }
};

// STATUSTEXT (#253, common.xml)
struct Statustext {
  static constexpr std::uint32_t kId = 253;
  static constexpr std::uint8_t kCrcExtra = 83;
  static constexpr std::uint8_t kMinLength = 51;
  static constexpr std::uint8_t kMaxLength = 54;
  static constexpr const char* kName = "STATUSTEXT";
  std::uint8_t severity{};  // MAV_SEVERITY
  std::array<char, 50> text{};
  std::uint16_t id{};  // extension
  std::uint8_t chunk_seq{};  // extension
  bool operator==(const Statustext&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 4> kFieldNames = {"severity", "text", "id", "chunk_seq"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.severity);
    f(m.text);
    f(m.id);
    f(m.chunk_seq);
  }
};

// MISSION_CURRENT (#42, common.xml)
struct MissionCurrent {
  static constexpr std::uint32_t kId = 42;
  static constexpr std::uint8_t kCrcExtra = 28;
  static constexpr std::uint8_t kMinLength = 2;
  static constexpr std::uint8_t kMaxLength = 18;
  static constexpr const char* kName = "MISSION_CURRENT";
  std::uint16_t seq{};
  std::uint16_t total{};  // extension
  std::uint8_t mission_state{};  // MISSION_STATE, extension
  std::uint8_t mission_mode{};  // extension
  std::uint32_t mission_id{};  // extension
  std::uint32_t fence_id{};  // extension
  std::uint32_t rally_points_id{};  // extension
  bool operator==(const MissionCurrent&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 7> kFieldNames = {
      "seq", "total", "mission_state", "mission_mode", "mission_id", "fence_id", "rally_points_id"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.seq);
    f(m.total);
    f(m.mission_state);
    f(m.mission_mode);
    f(m.mission_id);
    f(m.fence_id);
    f(m.rally_points_id);
  }
};

// MISSION_ITEM_REACHED (#46, common.xml)
struct MissionItemReached {
  static constexpr std::uint32_t kId = 46;
  static constexpr std::uint8_t kCrcExtra = 11;
  static constexpr std::uint8_t kMinLength = 2;
  static constexpr std::uint8_t kMaxLength = 2;
  static constexpr const char* kName = "MISSION_ITEM_REACHED";
  std::uint16_t seq{};
  bool operator==(const MissionItemReached&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 1> kFieldNames = {"seq"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.seq);
  }
};

// MISSION_COUNT (#44, common.xml)
struct MissionCount {
  static constexpr std::uint32_t kId = 44;
  static constexpr std::uint8_t kCrcExtra = 221;
  static constexpr std::uint8_t kMinLength = 4;
  static constexpr std::uint8_t kMaxLength = 9;
  static constexpr const char* kName = "MISSION_COUNT";
  std::uint16_t count{};
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::uint8_t mission_type{};  // MAV_MISSION_TYPE, extension
  std::uint32_t opaque_id{};  // extension
  bool operator==(const MissionCount&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 5> kFieldNames = {
      "count", "target_system", "target_component", "mission_type", "opaque_id"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.count);
    f(m.target_system);
    f(m.target_component);
    f(m.mission_type);
    f(m.opaque_id);
  }
};

// MISSION_REQUEST_INT (#51, common.xml)
struct MissionRequestInt {
  static constexpr std::uint32_t kId = 51;
  static constexpr std::uint8_t kCrcExtra = 196;
  static constexpr std::uint8_t kMinLength = 4;
  static constexpr std::uint8_t kMaxLength = 5;
  static constexpr const char* kName = "MISSION_REQUEST_INT";
  std::uint16_t seq{};
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::uint8_t mission_type{};  // MAV_MISSION_TYPE, extension
  bool operator==(const MissionRequestInt&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 4> kFieldNames = {
      "seq", "target_system", "target_component", "mission_type"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.seq);
    f(m.target_system);
    f(m.target_component);
    f(m.mission_type);
  }
};

// MISSION_ITEM_INT (#73, common.xml)
struct MissionItemInt {
  static constexpr std::uint32_t kId = 73;
  static constexpr std::uint8_t kCrcExtra = 38;
  static constexpr std::uint8_t kMinLength = 37;
  static constexpr std::uint8_t kMaxLength = 38;
  static constexpr const char* kName = "MISSION_ITEM_INT";
  float param1{};
  float param2{};
  float param3{};
  float param4{};
  std::int32_t x{};
  std::int32_t y{};
  float z{};
  std::uint16_t seq{};
  std::uint16_t command{};  // MAV_CMD
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::uint8_t frame{};  // MAV_FRAME
  std::uint8_t current{};
  std::uint8_t autocontinue{};
  std::uint8_t mission_type{};  // MAV_MISSION_TYPE, extension
  bool operator==(const MissionItemInt&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 15> kFieldNames = {
      "param1", "param2", "param3", "param4", "x", "y", "z", "seq", "command", "target_system", "target_component",
      "frame", "current", "autocontinue", "mission_type"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.param1);
    f(m.param2);
    f(m.param3);
    f(m.param4);
    f(m.x);
    f(m.y);
    f(m.z);
    f(m.seq);
    f(m.command);
    f(m.target_system);
    f(m.target_component);
    f(m.frame);
    f(m.current);
    f(m.autocontinue);
    f(m.mission_type);
  }
};

// MISSION_ACK (#47, common.xml)
struct MissionAck {
  static constexpr std::uint32_t kId = 47;
  static constexpr std::uint8_t kCrcExtra = 153;
  static constexpr std::uint8_t kMinLength = 3;
  static constexpr std::uint8_t kMaxLength = 8;
  static constexpr const char* kName = "MISSION_ACK";
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::uint8_t type{};  // MAV_MISSION_RESULT
  std::uint8_t mission_type{};  // MAV_MISSION_TYPE, extension
  std::uint32_t opaque_id{};  // extension
  bool operator==(const MissionAck&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 5> kFieldNames = {
      "target_system", "target_component", "type", "mission_type", "opaque_id"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.target_system);
    f(m.target_component);
    f(m.type);
    f(m.mission_type);
    f(m.opaque_id);
  }
};

// MISSION_CLEAR_ALL (#45, common.xml)
struct MissionClearAll {
  static constexpr std::uint32_t kId = 45;
  static constexpr std::uint8_t kCrcExtra = 232;
  static constexpr std::uint8_t kMinLength = 2;
  static constexpr std::uint8_t kMaxLength = 3;
  static constexpr const char* kName = "MISSION_CLEAR_ALL";
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::uint8_t mission_type{};  // MAV_MISSION_TYPE, extension
  bool operator==(const MissionClearAll&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 3> kFieldNames = {"target_system", "target_component", "mission_type"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.target_system);
    f(m.target_component);
    f(m.mission_type);
  }
};

// MISSION_SET_CURRENT (#41, common.xml)
struct MissionSetCurrent {
  static constexpr std::uint32_t kId = 41;
  static constexpr std::uint8_t kCrcExtra = 28;
  static constexpr std::uint8_t kMinLength = 4;
  static constexpr std::uint8_t kMaxLength = 4;
  static constexpr const char* kName = "MISSION_SET_CURRENT";
  std::uint16_t seq{};
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  bool operator==(const MissionSetCurrent&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 3> kFieldNames = {"seq", "target_system", "target_component"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.seq);
    f(m.target_system);
    f(m.target_component);
  }
};

// MISSION_REQUEST_LIST (#43, common.xml)
struct MissionRequestList {
  static constexpr std::uint32_t kId = 43;
  static constexpr std::uint8_t kCrcExtra = 132;
  static constexpr std::uint8_t kMinLength = 2;
  static constexpr std::uint8_t kMaxLength = 3;
  static constexpr const char* kName = "MISSION_REQUEST_LIST";
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::uint8_t mission_type{};  // MAV_MISSION_TYPE, extension
  bool operator==(const MissionRequestList&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 3> kFieldNames = {"target_system", "target_component", "mission_type"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.target_system);
    f(m.target_component);
    f(m.mission_type);
  }
};

// COMMAND_LONG (#76, common.xml)
struct CommandLong {
  static constexpr std::uint32_t kId = 76;
  static constexpr std::uint8_t kCrcExtra = 152;
  static constexpr std::uint8_t kMinLength = 33;
  static constexpr std::uint8_t kMaxLength = 33;
  static constexpr const char* kName = "COMMAND_LONG";
  float param1{};
  float param2{};
  float param3{};
  float param4{};
  float param5{};
  float param6{};
  float param7{};
  std::uint16_t command{};  // MAV_CMD
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::uint8_t confirmation{};
  bool operator==(const CommandLong&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 11> kFieldNames = {
      "param1", "param2", "param3", "param4", "param5", "param6", "param7", "command", "target_system",
      "target_component", "confirmation"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.param1);
    f(m.param2);
    f(m.param3);
    f(m.param4);
    f(m.param5);
    f(m.param6);
    f(m.param7);
    f(m.command);
    f(m.target_system);
    f(m.target_component);
    f(m.confirmation);
  }
};

// COMMAND_INT (#75, common.xml)
struct CommandInt {
  static constexpr std::uint32_t kId = 75;
  static constexpr std::uint8_t kCrcExtra = 158;
  static constexpr std::uint8_t kMinLength = 35;
  static constexpr std::uint8_t kMaxLength = 35;
  static constexpr const char* kName = "COMMAND_INT";
  float param1{};
  float param2{};
  float param3{};
  float param4{};
  std::int32_t x{};
  std::int32_t y{};
  float z{};
  std::uint16_t command{};  // MAV_CMD
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::uint8_t frame{};  // MAV_FRAME
  std::uint8_t current{};
  std::uint8_t autocontinue{};
  bool operator==(const CommandInt&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 13> kFieldNames = {
      "param1", "param2", "param3", "param4", "x", "y", "z", "command", "target_system", "target_component",
      "frame", "current", "autocontinue"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.param1);
    f(m.param2);
    f(m.param3);
    f(m.param4);
    f(m.x);
    f(m.y);
    f(m.z);
    f(m.command);
    f(m.target_system);
    f(m.target_component);
    f(m.frame);
    f(m.current);
    f(m.autocontinue);
  }
};

// COMMAND_ACK (#77, common.xml)
struct CommandAck {
  static constexpr std::uint32_t kId = 77;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::uint8_t kMinLength = 3;
  static constexpr std::uint8_t kMaxLength = 10;
  static constexpr const char* kName = "COMMAND_ACK";
  std::uint16_t command{};  // MAV_CMD
  std::uint8_t result{};  // MAV_RESULT
  std::uint8_t progress{};  // %, extension
  std::int32_t result_param2{};  // extension
  std::uint8_t target_system{};  // extension
  std::uint8_t target_component{};  // extension
  bool operator==(const CommandAck&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 6> kFieldNames = {
      "command", "result", "progress", "result_param2", "target_system", "target_component"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.command);
    f(m.result);
    f(m.progress);
    f(m.result_param2);
    f(m.target_system);
    f(m.target_component);
  }
};

// PARAM_REQUEST_LIST (#21, common.xml)
struct ParamRequestList {
  static constexpr std::uint32_t kId = 21;
  static constexpr std::uint8_t kCrcExtra = 159;
  static constexpr std::uint8_t kMinLength = 2;
  static constexpr std::uint8_t kMaxLength = 2;
  static constexpr const char* kName = "PARAM_REQUEST_LIST";
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  bool operator==(const ParamRequestList&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 2> kFieldNames = {"target_system", "target_component"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.target_system);
    f(m.target_component);
  }
};

// PARAM_REQUEST_READ (#20, common.xml)
struct ParamRequestRead {
  static constexpr std::uint32_t kId = 20;
  static constexpr std::uint8_t kCrcExtra = 214;
  static constexpr std::uint8_t kMinLength = 20;
  static constexpr std::uint8_t kMaxLength = 20;
  static constexpr const char* kName = "PARAM_REQUEST_READ";
  std::int16_t param_index{};
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::array<char, 16> param_id{};
  bool operator==(const ParamRequestRead&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 4> kFieldNames = {
      "param_index", "target_system", "target_component", "param_id"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.param_index);
    f(m.target_system);
    f(m.target_component);
    f(m.param_id);
  }
};

// PARAM_VALUE (#22, common.xml)
struct ParamValue {
  static constexpr std::uint32_t kId = 22;
  static constexpr std::uint8_t kCrcExtra = 220;
  static constexpr std::uint8_t kMinLength = 25;
  static constexpr std::uint8_t kMaxLength = 25;
  static constexpr const char* kName = "PARAM_VALUE";
  float param_value{};
  std::uint16_t param_count{};
  std::uint16_t param_index{};
  std::array<char, 16> param_id{};
  std::uint8_t param_type{};  // MAV_PARAM_TYPE
  bool operator==(const ParamValue&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 5> kFieldNames = {
      "param_value", "param_count", "param_index", "param_id", "param_type"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.param_value);
    f(m.param_count);
    f(m.param_index);
    f(m.param_id);
    f(m.param_type);
  }
};

// PARAM_SET (#23, common.xml)
struct ParamSet {
  static constexpr std::uint32_t kId = 23;
  static constexpr std::uint8_t kCrcExtra = 168;
  static constexpr std::uint8_t kMinLength = 23;
  static constexpr std::uint8_t kMaxLength = 23;
  static constexpr const char* kName = "PARAM_SET";
  float param_value{};
  std::uint8_t target_system{};
  std::uint8_t target_component{};
  std::array<char, 16> param_id{};
  std::uint8_t param_type{};  // MAV_PARAM_TYPE
  bool operator==(const ParamSet&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 5> kFieldNames = {
      "param_value", "target_system", "target_component", "param_id", "param_type"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.param_value);
    f(m.target_system);
    f(m.target_component);
    f(m.param_id);
    f(m.param_type);
  }
};

// VISION_POSITION_ESTIMATE (#102, common.xml)
struct VisionPositionEstimate {
  static constexpr std::uint32_t kId = 102;
  static constexpr std::uint8_t kCrcExtra = 158;
  static constexpr std::uint8_t kMinLength = 32;
  static constexpr std::uint8_t kMaxLength = 117;
  static constexpr const char* kName = "VISION_POSITION_ESTIMATE";
  std::uint64_t usec{};  // us
  float x{};  // m
  float y{};  // m
  float z{};  // m
  float roll{};  // rad
  float pitch{};  // rad
  float yaw{};  // rad
  std::array<float, 21> covariance{};  // extension
  std::uint8_t reset_counter{};  // extension
  bool operator==(const VisionPositionEstimate&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 9> kFieldNames = {
      "usec", "x", "y", "z", "roll", "pitch", "yaw", "covariance", "reset_counter"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.usec);
    f(m.x);
    f(m.y);
    f(m.z);
    f(m.roll);
    f(m.pitch);
    f(m.yaw);
    f(m.covariance);
    f(m.reset_counter);
  }
};

// ATT_POS_MOCAP (#138, common.xml)
struct AttPosMocap {
  static constexpr std::uint32_t kId = 138;
  static constexpr std::uint8_t kCrcExtra = 109;
  static constexpr std::uint8_t kMinLength = 36;
  static constexpr std::uint8_t kMaxLength = 120;
  static constexpr const char* kName = "ATT_POS_MOCAP";
  std::uint64_t time_usec{};  // us
  std::array<float, 4> q{};
  float x{};  // m
  float y{};  // m
  float z{};  // m
  std::array<float, 21> covariance{};  // extension
  bool operator==(const AttPosMocap&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 6> kFieldNames = {"time_usec", "q", "x", "y", "z", "covariance"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.time_usec);
    f(m.q);
    f(m.x);
    f(m.y);
    f(m.z);
    f(m.covariance);
  }
};

// TIMESYNC (#111, common.xml)
struct Timesync {
  static constexpr std::uint32_t kId = 111;
  static constexpr std::uint8_t kCrcExtra = 34;
  static constexpr std::uint8_t kMinLength = 16;
  static constexpr std::uint8_t kMaxLength = 18;
  static constexpr const char* kName = "TIMESYNC";
  std::int64_t tc1{};  // ns
  std::int64_t ts1{};  // ns
  std::uint8_t target_system{};  // extension
  std::uint8_t target_component{};  // extension
  bool operator==(const Timesync&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 4> kFieldNames = {"tc1", "ts1", "target_system", "target_component"};
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.tc1);
    f(m.ts1);
    f(m.target_system);
    f(m.target_component);
  }
};

// CAMERA_IMAGE_CAPTURED (#263, common.xml)
struct CameraImageCaptured {
  static constexpr std::uint32_t kId = 263;
  static constexpr std::uint8_t kCrcExtra = 133;
  static constexpr std::uint8_t kMinLength = 255;
  static constexpr std::uint8_t kMaxLength = 255;
  static constexpr const char* kName = "CAMERA_IMAGE_CAPTURED";
  std::uint64_t time_utc{};  // us
  std::uint32_t time_boot_ms{};  // ms
  std::int32_t lat{};  // degE7
  std::int32_t lon{};  // degE7
  std::int32_t alt{};  // mm
  std::int32_t relative_alt{};  // mm
  std::array<float, 4> q{};
  std::int32_t image_index{};
  std::uint8_t camera_id{};
  std::int8_t capture_result{};  // MAV_BOOL
  std::array<char, 205> file_url{};
  bool operator==(const CameraImageCaptured&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 11> kFieldNames = {
      "time_utc", "time_boot_ms", "lat", "lon", "alt", "relative_alt", "q", "image_index", "camera_id",
      "capture_result", "file_url"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.time_utc);
    f(m.time_boot_ms);
    f(m.lat);
    f(m.lon);
    f(m.alt);
    f(m.relative_alt);
    f(m.q);
    f(m.image_index);
    f(m.camera_id);
    f(m.capture_result);
    f(m.file_url);
  }
};

// ESTIMATOR_STATUS (#230, common.xml)
struct EstimatorStatus {
  static constexpr std::uint32_t kId = 230;
  static constexpr std::uint8_t kCrcExtra = 163;
  static constexpr std::uint8_t kMinLength = 42;
  static constexpr std::uint8_t kMaxLength = 42;
  static constexpr const char* kName = "ESTIMATOR_STATUS";
  std::uint64_t time_usec{};  // us
  float vel_ratio{};
  float pos_horiz_ratio{};
  float pos_vert_ratio{};
  float mag_ratio{};
  float hagl_ratio{};
  float tas_ratio{};
  float pos_horiz_accuracy{};  // m
  float pos_vert_accuracy{};  // m
  std::uint16_t flags{};  // ESTIMATOR_STATUS_FLAGS
  bool operator==(const EstimatorStatus&) const = default;
  // The fields' names as the definition spells them, in wire order.
  static constexpr std::array<const char*, 10> kFieldNames = {
      "time_usec", "vel_ratio", "pos_horiz_ratio", "pos_vert_ratio", "mag_ratio", "hagl_ratio", "tas_ratio",
      "pos_horiz_accuracy", "pos_vert_accuracy", "flags"
  };
  // Every field in wire order (by size, extension fields last).
  template <class Self, class F>
  static void fields(Self& m, F&& f) {
    f(m.time_usec);
    f(m.vel_ratio);
    f(m.pos_horiz_ratio);
    f(m.pos_vert_ratio);
    f(m.mag_ratio);
    f(m.hagl_ratio);
    f(m.tas_ratio);
    f(m.pos_horiz_accuracy);
    f(m.pos_vert_accuracy);
    f(m.flags);
  }
};

// --- serialisation ---------------------------------------------------------------
namespace detail {

template <class T>
void put_scalar(std::uint8_t*& p, T v) noexcept {
  using U = std::conditional_t<sizeof(T) == 1, std::uint8_t,
                               std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                                  std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
  const U u = std::bit_cast<U>(v);
  for (std::size_t i = 0; i < sizeof(T); ++i) *p++ = static_cast<std::uint8_t>(u >> (8 * i));
}
template <class T>
void get_scalar(const std::uint8_t*& p, T& v) noexcept {
  using U = std::conditional_t<sizeof(T) == 1, std::uint8_t,
                               std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                                  std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;
  U u = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) u = static_cast<U>(u | (static_cast<U>(*p++) << (8 * i)));
  v = std::bit_cast<T>(u);
}

struct Writer {
  std::uint8_t* p;
  template <class T>
  void operator()(const T& v) noexcept {
    put_scalar(p, v);
  }
  template <class T, std::size_t N>
  void operator()(const std::array<T, N>& a) noexcept {
    for (const T& v : a) put_scalar(p, v);
  }
};
struct Reader {
  const std::uint8_t* p;
  template <class T>
  void operator()(T& v) noexcept {
    get_scalar(p, v);
  }
  template <class T, std::size_t N>
  void operator()(std::array<T, N>& a) noexcept {
    for (T& v : a) get_scalar(p, v);
  }
};

template <class M>
constexpr MessageInfo info_of() noexcept {
  return MessageInfo{M::kId, M::kCrcExtra, M::kMinLength, M::kMaxLength, M::kName};
}

}  // namespace detail

// The message's fields in wire order into `out` (at least M::kMaxLength bytes). Returns M::kMaxLength.
template <class M>
std::size_t pack(const M& m, std::uint8_t* out) noexcept {
  detail::Writer w{out};
  M::fields(m, w);
  return M::kMaxLength;
}
// The message from a payload readable up to M::kMaxLength bytes (a Frame's
// payload is: zero past its length).
template <class M>
void unpack(const std::uint8_t* payload, M& m) noexcept {
  detail::Reader r{payload};
  M::fields(m, r);
}

// A v2 frame of the message into `out` (zero-trimmed; signed with a signer).
// Returns its size, or 0 when `cap` is too small (frame_capacity(M::kMaxLength, signed) always fits).
template <class M>
std::size_t encode(const M& m, const FrameHeader& h, std::uint8_t* out, std::size_t cap, Signer* signer = nullptr) noexcept {
  std::array<std::uint8_t, kMaxPayload> payload;
  const std::size_t len = pack(m, payload.data());
  return encode_frame(h, M::kId, M::kCrcExtra, payload.data(), len, out, cap, signer);
}
// The message of a decoded frame; false when the frame carries another message.
template <class M>
bool decode(const Frame& f, M& m) noexcept {
  if (f.msgid != M::kId) return false;
  unpack(f.payload.data(), m);
  return true;
}

// Calls f(M{}) once for every message type here (for tests and tables).
template <class F>
void for_each_message_type(F&& f) {
  f(Heartbeat{});
  f(SysStatus{});
  f(ParamRequestRead{});
  f(ParamRequestList{});
  f(ParamValue{});
  f(ParamSet{});
  f(Attitude{});
  f(LocalPositionNed{});
  f(MissionSetCurrent{});
  f(MissionCurrent{});
  f(MissionRequestList{});
  f(MissionCount{});
  f(MissionClearAll{});
  f(MissionItemReached{});
  f(MissionAck{});
  f(GpsGlobalOrigin{});
  f(MissionRequestInt{});
  f(MissionItemInt{});
  f(CommandInt{});
  f(CommandLong{});
  f(CommandAck{});
  f(VisionPositionEstimate{});
  f(Timesync{});
  f(AttPosMocap{});
  f(BatteryStatus{});
  f(EstimatorStatus{});
  f(HomePosition{});
  f(ExtendedSysState{});
  f(Statustext{});
  f(CameraImageCaptured{});
}

// The table known_messages() returns, sorted by id.
inline constexpr std::array<MessageInfo, 30> kMessageTable = {
    detail::info_of<Heartbeat>(),
    detail::info_of<SysStatus>(),
    detail::info_of<ParamRequestRead>(),
    detail::info_of<ParamRequestList>(),
    detail::info_of<ParamValue>(),
    detail::info_of<ParamSet>(),
    detail::info_of<Attitude>(),
    detail::info_of<LocalPositionNed>(),
    detail::info_of<MissionSetCurrent>(),
    detail::info_of<MissionCurrent>(),
    detail::info_of<MissionRequestList>(),
    detail::info_of<MissionCount>(),
    detail::info_of<MissionClearAll>(),
    detail::info_of<MissionItemReached>(),
    detail::info_of<MissionAck>(),
    detail::info_of<GpsGlobalOrigin>(),
    detail::info_of<MissionRequestInt>(),
    detail::info_of<MissionItemInt>(),
    detail::info_of<CommandInt>(),
    detail::info_of<CommandLong>(),
    detail::info_of<CommandAck>(),
    detail::info_of<VisionPositionEstimate>(),
    detail::info_of<Timesync>(),
    detail::info_of<AttPosMocap>(),
    detail::info_of<BatteryStatus>(),
    detail::info_of<EstimatorStatus>(),
    detail::info_of<HomePosition>(),
    detail::info_of<ExtendedSysState>(),
    detail::info_of<Statustext>(),
    detail::info_of<CameraImageCaptured>(),
};

}  // namespace drivers::mavlink

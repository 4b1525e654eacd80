#pragma once
// The values a ground station reads (and, where safe, sets) through MAVLink's
// parameter protocol: PARAM_REQUEST_LIST, PARAM_REQUEST_READ, PARAM_SET,
// answered with PARAM_VALUE. Plain data, so that the vehicle description can
// list its values (firmware/vehicle_description.hpp, vehicle_parameters())
// without depending on the link.
//
// Every value is MAV_PARAM_TYPE_REAL32, whole numbers included: integer types
// travel in PARAM_VALUE's float field either cast or byte-for-byte depending
// on the autopilot (MAV_PROTOCOL_CAPABILITY_PARAM_ENCODE_BYTEWISE), and a
// float is read the same way by every ground station.
#include <array>
#include <cstddef>
#include <cstring>
#include <string_view>

namespace firmware {

struct LinkParameter {
  std::array<char, 16> id{};  // MAVLink's param_id: up to 16 characters, NUL-padded
  float value = 0.0f;
  // Read-only values are answered, never changed: a PARAM_SET on one is
  // answered with the value it keeps and a STATUSTEXT saying why.
  bool read_only = true;
  float min = 0.0f, max = 0.0f;  // a settable value's range (inclusive)
};

// A parameter named `id` (cut to 16 characters).
inline LinkParameter link_parameter(std::string_view id, double value) noexcept {
  LinkParameter p;
  std::memcpy(p.id.data(), id.data(), id.size() < p.id.size() ? id.size() : p.id.size());
  p.value = static_cast<float>(value);
  return p;
}

// The id as text (without the padding).
inline std::string_view id_of(const LinkParameter& p) noexcept {
  std::size_t n = 0;
  while (n < p.id.size() && p.id[n] != '\0') ++n;
  return {p.id.data(), n};
}

}  // namespace firmware

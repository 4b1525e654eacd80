// Our codec against frames written by a real implementation (c_library_v2;
// golden_frames.hpp says how they were made): each decodes to the values the
// library packed, and our encoder writes the same bytes again, unsigned,
// signed (same key, link id and timestamp) and, for v1, decoded.
#include <catch2/catch.hpp>

#include <variant>

#include "tests/drivers/mavlink/golden_frames.hpp"
#include "tests/drivers/mavlink/mavlink_test_support.hpp"

using namespace mavlink_test;
namespace g = mavlink_golden;

namespace {

using AnyMessage = std::variant<Heartbeat, Attitude, CommandLong, Statustext, MissionItemInt, SysStatus, ParamValue>;

struct Golden {
  AnyMessage message;
  std::uint8_t system_id;
  std::uint8_t component_id;
  std::vector<std::uint8_t> v2, v1, signed_bytes;
};

template <std::size_t N>
std::vector<std::uint8_t> bytes(const std::uint8_t (&a)[N]) {
  return {a, a + N};
}

// The values the generator packed (golden_frames.hpp), in its order.
std::vector<Golden> golden_messages() {
  std::vector<Golden> out;
  Heartbeat hb;
  hb.type = 2;
  hb.autopilot = 0;
  hb.base_mode = 0x81;
  hb.custom_mode = 196608;
  hb.system_status = 4;
  CHECK(hb.mavlink_version == 3);  // our default, as the library's pack() sets it
  out.push_back({hb, 1, 1, bytes(g::kHeartbeatV2), bytes(g::kHeartbeatV1), bytes(g::kHeartbeatSigned)});
  Attitude at;
  at.time_boot_ms = 123456;
  at.roll = 0.1f;
  at.pitch = -0.2f;
  at.yaw = 3.0f;
  at.rollspeed = 0.01f;
  at.pitchspeed = -0.02f;
  at.yawspeed = 0.5f;
  out.push_back({at, 1, 1, bytes(g::kAttitudeV2), bytes(g::kAttitudeV1), bytes(g::kAttitudeSigned)});
  CommandLong cl;
  cl.target_system = 1;
  cl.target_component = 1;
  cl.command = 400;
  cl.param1 = 1.0f;
  out.push_back({cl, 255, 190, bytes(g::kCommandLongV2), {}, bytes(g::kCommandLongSigned)});
  Statustext st;
  st.severity = 4;
  st.text = text<50>("Low battery: 10.5 V");
  out.push_back({st, 1, 1, bytes(g::kStatustextV2), {}, bytes(g::kStatustextSigned)});
  MissionItemInt mi;
  mi.target_system = 1;
  mi.target_component = 1;
  mi.seq = 3;
  mi.frame = 6;
  mi.command = 16;
  mi.current = 0;
  mi.autocontinue = 1;
  mi.param1 = 0.5f;
  mi.param2 = 2.0f;
  mi.param3 = 0.0f;
  mi.param4 = 90.0f;
  mi.x = 473977418;
  mi.y = 85455939;
  mi.z = 12.5f;
  mi.mission_type = 0;
  out.push_back({mi, 255, 190, bytes(g::kMissionItemIntV2), {}, bytes(g::kMissionItemIntSigned)});
  SysStatus ss;
  ss.onboard_control_sensors_present = 0x0020002F;
  ss.onboard_control_sensors_enabled = 0x0020002F;
  ss.onboard_control_sensors_health = 0x0020000F;
  ss.load = 250;
  ss.voltage_battery = 11800;
  ss.current_battery = 1520;
  ss.drop_rate_comm = 10;
  ss.battery_remaining = 72;
  ss.onboard_control_sensors_present_extended = 1;
  ss.onboard_control_sensors_enabled_extended = 1;
  ss.onboard_control_sensors_health_extended = 0;
  out.push_back({ss, 1, 1, bytes(g::kSysStatusV2), {}, bytes(g::kSysStatusSigned)});
  ParamValue pv;
  pv.param_id = text<16>("MPC_XY_VEL_MAX");
  pv.param_value = 5.0f;
  pv.param_type = 9;
  pv.param_count = 100;
  pv.param_index = 7;
  out.push_back({pv, 1, 1, bytes(g::kParamValueV2), {}, bytes(g::kParamValueSigned)});
  return out;
}

SigningKey golden_key() {
  SigningKey k{};
  for (std::size_t i = 0; i < k.size(); ++i) k[i] = static_cast<std::uint8_t>(0xA0 + i);
  return k;
}
constexpr std::uint64_t kGoldenTimestamp = 37876543210000ull;

}  // namespace

TEST_CASE("frames written by c_library_v2 decode to the values it packed, and re-encode to the same bytes") {
  const auto all = golden_messages();
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Golden& gm = all[i];
    std::visit(
        [&](const auto& expected) {
          using M = std::decay_t<decltype(expected)>;
          INFO(M::kName);
          MavlinkDecoder d;
          const auto ev = decode_all(d, gm.v2);
          REQUIRE(ev.size() == 1);
          REQUIRE(ev[0].kind == MavlinkEvent::frame);
          const Frame& f = ev[0].frame;
          CHECK(f.seq == i);  // the library's channel counted them
          CHECK(f.system_id == gm.system_id);
          CHECK(f.component_id == gm.component_id);
          M got;
          REQUIRE(decode(f, got));
          CHECK(got == expected);
          FrameHeader h;
          h.seq = f.seq;
          h.system_id = f.system_id;
          h.component_id = f.component_id;
          CHECK(frame_bytes(expected, h) == gm.v2);
        },
        gm.message);
  }
}

TEST_CASE("signed frames written by c_library_v2 verify with its key, and our signer writes the same bytes") {
  const auto all = golden_messages();
  MavlinkDecoder d;
  d.set_signing_key(golden_key());
  for (std::size_t i = 0; i < all.size(); ++i) {
    const Golden& gm = all[i];
    std::visit(
        [&](const auto& expected) {
          using M = std::decay_t<decltype(expected)>;
          INFO(M::kName);
          const auto ev = decode_all(d, gm.signed_bytes);  // one decoder: one stream per (sys, comp, link)
          REQUIRE(ev.size() == 1);
          REQUIRE(ev[0].kind == MavlinkEvent::frame);
          const Frame& f = ev[0].frame;
          CHECK(f.is_signed);
          CHECK(f.auth == Auth::verified);
          CHECK(f.link_id == 3);
          CHECK(f.timestamp == kGoldenTimestamp + i);
          M got;
          REQUIRE(decode(f, got));
          CHECK(got == expected);
          Signer s;
          s.key = golden_key();
          s.link_id = 3;
          s.timestamp = kGoldenTimestamp + i;
          FrameHeader h;
          h.seq = f.seq;
          h.system_id = f.system_id;
          h.component_id = f.component_id;
          CHECK(frame_bytes(expected, h, &s) == gm.signed_bytes);
        },
        gm.message);
  }
  CHECK(d.frames() == all.size());
  // The same frames again are replays.
  for (const Golden& gm : all) {
    const auto ev = decode_all(d, gm.signed_bytes);
    REQUIRE(ev.size() == 1);
    CHECK(ev[0].kind == MavlinkEvent::rejected);
    CHECK(ev[0].error == MavlinkError::replayed_timestamp);
  }
}

TEST_CASE("v1 frames written by c_library_v2 decode to the values it packed") {
  const auto all = golden_messages();
  MavlinkDecoder d;
  std::vector<std::uint8_t> stream;
  for (const Golden& gm : all) append(stream, gm.v1);
  const auto f = frames_of(decode_all(d, stream));
  REQUIRE(f.size() == 2);
  Heartbeat hb;
  REQUIRE(decode(f[0].frame, hb));
  CHECK(f[0].frame.version == 1);
  CHECK(f[0].frame.seq == 0);
  CHECK(hb == std::get<Heartbeat>(all[0].message));
  Attitude at;
  REQUIRE(decode(f[1].frame, at));
  CHECK(f[1].frame.seq == 1);
  CHECK(at == std::get<Attitude>(all[1].message));
}

TEST_CASE("one stream of every golden frame, glued together, decodes frame by frame") {
  std::vector<std::uint8_t> stream;
  std::size_t n = 0;
  for (const Golden& gm : golden_messages()) {
    for (const auto* b : {&gm.v2, &gm.v1, &gm.signed_bytes}) {
      if (b->empty()) continue;
      append(stream, *b);
      ++n;
    }
  }
  MavlinkDecoder d;
  const auto ev = decode_all(d, stream, true);
  CHECK(frames_of(ev).size() == n);
  CHECK(ev.size() == n);
  CHECK(d.garbage_bytes() == 0);
}

namespace {

// The value the generator wrote for element `el` of the field `name`
// (golden_frames.hpp, kEveryMessage).
std::uint32_t name_hash(const char* s, std::uint32_t el) {
  std::uint32_t h = 2166136261u;
  for (; *s != 0; ++s) h = (h ^ static_cast<std::uint8_t>(*s)) * 16777619u;
  return h ^ (el * 0x9E3779B9u);
}
template <class T>
T field_value(const char* name, std::uint32_t el) {
  const std::uint32_t h = name_hash(name, el);
  if constexpr (std::is_same_v<T, char>) {
    return static_cast<char>('a' + h % 26);
  } else if constexpr (std::is_same_v<T, float>) {
    return static_cast<float>(h % 100000u) / 16.0f;
  } else if constexpr (std::is_same_v<T, double>) {
    return static_cast<double>(h % 1000000u) / 16.0;
  } else if constexpr (sizeof(T) == 8) {
    return static_cast<T>((static_cast<std::uint64_t>(h) << 32) | static_cast<std::uint32_t>(h * 2654435761u));
  } else {
    return static_cast<T>(h);
  }
}

// Sets every field of m by its name (M::kFieldNames, in the order fields() visits).
template <class M>
M by_name() {
  M m;
  std::size_t i = 0;
  M::fields(m, [&](auto& field) {
    using F = std::decay_t<decltype(field)>;
    const char* name = M::kFieldNames[i++];
    if constexpr (std::is_arithmetic_v<F>) {
      field = field_value<F>(name, 0);
    } else {
      for (std::uint32_t e = 0; e < field.size(); ++e) field[e] = field_value<typename F::value_type>(name, e);
    }
  });
  return m;
}

}  // namespace

TEST_CASE("every message with each field set by its name matches the frame c_library_v2 wrote with its own field table") {
  std::size_t checked = 0;
  for_each_message_type([&](auto proto) {
    using M = decltype(proto);
    INFO(M::kName);
    const g::GoldenFrame* golden = nullptr;
    for (const auto& gf : g::kEveryMessage) {
      if (gf.id == M::kId) golden = &gf;
    }
    REQUIRE(golden != nullptr);
    CHECK(std::string(golden->name) == M::kName);
    const M expected = by_name<M>();
    const std::vector<std::uint8_t> want(golden->bytes.begin(), golden->bytes.begin() + static_cast<long>(golden->size));
    MavlinkDecoder d;
    const auto ev = decode_all(d, want);
    REQUIRE(ev.size() == 1);
    REQUIRE(ev[0].kind == MavlinkEvent::frame);
    M got;
    REQUIRE(decode(ev[0].frame, got));
    CHECK(got == expected);
    FrameHeader h;
    h.seq = ev[0].frame.seq;
    h.system_id = 1;
    h.component_id = 1;
    CHECK(frame_bytes(expected, h) == want);
    ++checked;
  });
  CHECK(checked == 30);
  CHECK(std::size(g::kEveryMessage) == 30);
}

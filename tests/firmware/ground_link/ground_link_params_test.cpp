// The parameter protocol of the vehicle's MAVLink endpoint: the list a ground
// station asks for at start-up, single reads, and sets (signed, in range,
// only the stream rates), answered with the value the vehicle holds.
#include <catch2/catch.hpp>

#include <set>
#include <string>

#include "firmware/ground_link/ground_link.hpp"
#include "firmware/vehicle_description.hpp"
#include "tests/firmware/ground_link/link_rig.hpp"

using namespace firmware;
using namespace test_ground_link;

namespace {

GroundLinkConfig with_vehicle() {
  GroundLinkConfig c = keyed();
  c.parameters = vehicle_parameters(builtin_vehicle());
  return c;
}

std::array<char, 16> id(const char* name) {
  std::array<char, 16> a{};
  for (std::size_t i = 0; i < a.size() && name[i] != '\0'; ++i) a[i] = name[i];
  return a;
}

std::string name_of(const ml::ParamValue& v) { return std::string(v.param_id.data(), strnlen(v.param_id.data(), 16)); }

ml::ParamSet set_of(const char* name, float value) {
  ml::ParamSet s;
  s.param_id = id(name);
  s.param_value = value;
  s.param_type = 9;
  s.target_system = 1;
  s.target_component = 1;
  return s;
}

ml::ParamRequestRead read_of(const char* name, std::int16_t index = -1) {
  ml::ParamRequestRead r;
  r.param_id = id(name);
  r.param_index = index;
  r.target_system = 1;
  r.target_component = 1;
  return r;
}

// The last PARAM_VALUE the vehicle sent for `name` (nullopt: none).
std::optional<ml::ParamValue> last_value(const Rig& r, const char* name) {
  std::optional<ml::ParamValue> got;
  for (const auto& v : r.gcs.all<ml::ParamValue>()) {
    if (name_of(v) == name) got = v;
  }
  return got;
}

}  // namespace

TEST_CASE("the vehicle description's values are parameters with unique MAVLink ids and the description's values") {
  const VehicleDescription& v = builtin_vehicle();
  const std::vector<LinkParameter> ps = vehicle_parameters(v);
  std::set<std::string> names;
  for (const LinkParameter& p : ps) {
    CHECK(p.read_only);
    CHECK(!id_of(p).empty());
    CHECK(names.insert(std::string(id_of(p))).second);
  }
  auto value = [&](const char* n) {
    for (const LinkParameter& p : ps) {
      if (id_of(p) == n) return static_cast<double>(p.value);
    }
    FAIL("no parameter " << n);
    return 0.0;
  };
  CHECK(value("BAT_CELLS") == v.battery.cells);
  CHECK(value("BAT_CRIT_V") == Approx(v.battery.critical_v));
  CHECK(value("LAS_MIR_B_LAST") == v.scanner.mirror[1].last);
  CHECK(value("CAM_FU") == Approx(v.camera.calibration.fu));
  CHECK(value("LL_POLL_HZ") == Approx(v.autopilot.poll_rate_hz));
}

TEST_CASE("a parameter list request gets every parameter once, in index order, paced one a step") {
  Rig r(with_vehicle());
  ml::ParamRequestList list;
  list.target_system = 1;
  list.target_component = 1;
  r.gcs.send(list, false);  // reading needs no signature
  r.step();
  CHECK(r.gcs.count(ml::ParamValue::kId) == 1);  // paced, not a burst that fills the radio
  for (int i = 0; i < 200; ++i) r.step(25 * kMs);
  const auto values = r.gcs.all<ml::ParamValue>();
  const std::size_t n = vehicle_parameters(builtin_vehicle()).size() + 10;  // and the ten stream rates
  REQUIRE(values.size() == n);
  for (std::size_t i = 0; i < n; ++i) {
    CHECK(values[i].param_index == i);
    CHECK(values[i].param_count == n);
    CHECK(values[i].param_type == 9);  // MAV_PARAM_TYPE_REAL32
  }
  CHECK(name_of(values[0]) == "BAT_CELLS");
  CHECK(values[0].param_value == 3.0f);
  CHECK(name_of(values[n - 10]) == "SR_HEARTBEAT");
  CHECK(name_of(values[n - 1]) == "SR_ESTIMATOR");
  CHECK(r.link.counters().param_lists == 1);
}

TEST_CASE("a parameter is read by name or by index, and an unknown one is not answered but counted") {
  Rig r(with_vehicle());
  r.gcs.send(read_of("LAS_MAX_RANGE"), false);
  r.step();
  const auto by_name = last_value(r, "LAS_MAX_RANGE");
  REQUIRE(by_name);
  CHECK(by_name->param_value == static_cast<float>(builtin_vehicle().scanner.max_range));
  r.gcs.send(read_of("", static_cast<std::int16_t>(by_name->param_index)), false);
  r.step();
  CHECK(r.gcs.all<ml::ParamValue>().size() == 2);
  CHECK(r.gcs.all<ml::ParamValue>()[1] == *by_name);
  r.gcs.send(read_of("NO_SUCH_PARAM"), false);
  r.gcs.send(read_of("", 999), false);
  r.step();
  CHECK(r.gcs.all<ml::ParamValue>().size() == 2);
  CHECK(r.link.counters().param_unknown == 2);
}

TEST_CASE("a signed set of a stream rate changes the stream and is answered with the new value") {
  Rig r(with_vehicle());
  r.gcs.send(set_of("SR_ATTITUDE", 2.0f), true);
  r.step();
  const auto v = last_value(r, "SR_ATTITUDE");
  REQUIRE(v);
  CHECK(v->param_value == 2.0f);
  CHECK(r.link.counters().param_sets_accepted == 1);
  const std::size_t before = r.gcs.count(ml::Attitude::kId);
  for (int i = 0; i < 100; ++i) r.step();  // 1 s
  const std::size_t in_a_second = r.gcs.count(ml::Attitude::kId) - before;
  CHECK(in_a_second >= 1);
  CHECK(in_a_second <= 3);  // 2 Hz, where the default is 10
  r.gcs.send(set_of("SR_ATTITUDE", 0.0f), true);  // off
  r.step();
  const std::size_t off = r.gcs.count(ml::Attitude::kId);
  for (int i = 0; i < 100; ++i) r.step();
  CHECK(r.gcs.count(ml::Attitude::kId) == off);
}

TEST_CASE("a set that is unsigned, read-only or out of range changes nothing and says why") {
  Rig r(with_vehicle());
  r.gcs.send(set_of("SR_ATTITUDE", 2.0f), false);  // unsigned
  r.step();
  r.gcs.send(set_of("BAT_CRIT_V", 9.0f), true);  // the vehicle description's
  r.step();
  r.gcs.send(set_of("SR_ATTITUDE", 1000.0f), true);
  r.step();
  r.gcs.send(set_of("SR_HEARTBEAT", 0.0f), true);  // the ground station would lose the vehicle
  r.step();
  r.gcs.send(set_of("NO_SUCH_PARAM", 1.0f), true);
  r.step();
  const auto values = r.gcs.all<ml::ParamValue>();
  REQUIRE(values.size() == 4);  // each known one answered with what it still is
  CHECK(name_of(values[0]) == "SR_ATTITUDE");
  CHECK(values[0].param_value == 10.0f);
  CHECK(name_of(values[1]) == "BAT_CRIT_V");
  CHECK(values[1].param_value == static_cast<float>(builtin_vehicle().battery.critical_v));
  CHECK(values[2].param_value == 10.0f);
  CHECK(name_of(values[3]) == "SR_HEARTBEAT");
  CHECK(values[3].param_value == 1.0f);
  const auto& c = r.link.counters();
  CHECK(c.param_set_denied == 1);
  CHECK(c.param_set_read_only == 1);
  CHECK(c.param_set_out_of_range == 2);
  CHECK(c.param_unknown == 1);
  CHECK(c.param_sets_accepted == 0);
  std::vector<std::string> texts;
  for (const auto& t : r.gcs.all<ml::Statustext>()) texts.emplace_back(t.text.data(), strnlen(t.text.data(), 50));
  REQUIRE(texts.size() == 5);
  CHECK(texts[0] == "param SR_ATTITUDE: unsigned");
  CHECK(texts[1].find("read-only") != std::string::npos);
  CHECK(texts[2] == "param SR_ATTITUDE: out of range");
  CHECK(texts[4] == "param NO_SUCH_PARAM: unknown");
}

TEST_CASE("parameter requests for another vehicle are not answered") {
  Rig r(with_vehicle());
  auto rd = read_of("BAT_CELLS");
  rd.target_system = 9;
  r.gcs.send(rd, false);
  auto st = set_of("SR_ATTITUDE", 2.0f);
  st.target_system = 9;
  r.gcs.send(st, true);
  r.step();
  CHECK(r.gcs.count(ml::ParamValue::kId) == 0);
  CHECK(r.link.counters().param_not_for_us == 2);
}

// libFuzzer target for the AscTec codec: frames, acks and payload parsers on
// arbitrary bytes.
#include <cstddef>
#include <cstdint>

#include "drivers/asctec/asctec_codec.hpp"

using namespace drivers::asctec;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  AsctecDecoder d;
  std::uint64_t frames = 0;
  for (std::size_t i = 0; i < size; ++i) {
    const AsctecEvent e = d.feed(data[i]);
    if (e != AsctecEvent::kFrame) continue;
    ++frames;
    const AsctecFrame& f = d.frame();
    if (f.length > kMaxPayload) __builtin_trap();
    BatterySample b;
    FlightStateSample s;
    AttitudeSample a;
    ImuSample imu;
    HeightSample h;
    ImuRawSample raw;
    RcSample rc;
    ControlOutputSample c;
    // Every parser on every payload: each must refuse what is too short.
    const bool ok_ll = parse_ll_status(f.payload.data(), f.length, 0, b, s);
    const bool ok_calc = parse_imu_calcdata(f.payload.data(), f.length, 0, a, imu, h);
    parse_imu_rawdata(f.payload.data(), f.length, 0, raw);
    parse_rc_data(f.payload.data(), f.length, 0, 2048, rc);
    parse_ctrl_out(f.payload.data(), f.length, 0, c);
    if (ok_ll != (f.length >= kLlStatusSize) || ok_calc != (f.length >= kImuCalcDataSize)) __builtin_trap();
    if (ok_calc && !(a.yaw_rad > -3.15 && a.yaw_rad < 3.15)) __builtin_trap();
  }
  if (frames != d.frames()) __builtin_trap();
  if (size >= 10) {
    AttitudeCommand cmd;
    cmd.roll_rad = static_cast<std::int8_t>(data[0]) * 0.01;
    cmd.pitch_rad = static_cast<std::int8_t>(data[1]) * 0.01;
    cmd.yaw_rate_rad_s = static_cast<std::int8_t>(data[2]) * 0.05;
    cmd.thrust = data[3] / 128.0;
    const CtrlInput ci = to_ctrl_input(cmd, CommandScale{});
    if (ci.pitch < -2047 || ci.pitch > 2047 || ci.thrust < 0 || ci.thrust > 4095) __builtin_trap();
    std::uint8_t out[20];
    if (encode_ctrl_input(ci, out) != 17) __builtin_trap();
  }
  return 0;
}

#include "firmware/sim/sim_description.hpp"

namespace firmware::sim {

hal::sim::laser::ScannerModel simulated_urg(const VehicleDescription& v) {
  const drivers::urg::UrgModel device;
  hal::sim::laser::ScannerModel m;
  m.calibration = laser_calibration(v, 0, device.ares * 3 / 4);  // steps 0..768, the SCIP range of a URG-04LX
  m.first_measured = v.scanner.first_step;
  m.last_measured = v.scanner.last_step;
  return m;
}

hal::replay::CameraCalibration simulated_camera(const VehicleDescription& v) { return v.camera.calibration; }

hal::sim::AttitudeTargets simulated_arm7_reads(const drivers::asctec::CtrlInput& c,
                                               const drivers::asctec::CommandScale& scale) {
  const drivers::asctec::AttitudeCommand a = drivers::asctec::from_ctrl_input(c, scale);
  hal::sim::AttitudeTargets t;
  t.roll = a.roll_rad;
  t.pitch = a.pitch_rad;
  t.yaw_rate = a.yaw_rate_rad_s;
  t.thrust = a.thrust;
  t.thrust_enabled = a.enable_thrust;
  t.yaw_stick = c.yaw / 2047.0;
  t.yaw_enabled = a.enable_yaw;
  return t;
}

std::function<hal::sim::AttitudeTargets(const hal::sim::AsctecReceivedCommand&)> simulated_arm7(
    const drivers::asctec::CommandScale& scale) {
  return [scale](const hal::sim::AsctecReceivedCommand& c) {
    drivers::asctec::CtrlInput w;
    w.pitch = c.pitch;
    w.roll = c.roll;
    w.yaw = c.yaw;
    w.thrust = c.thrust;
    w.ctrl = c.ctrl;
    return simulated_arm7_reads(w, scale);
  };
}

void apply_battery(const VehicleDescription& v, hal::sim::BatteryParams& b) {
  b.v_full = v.battery.full_v;
  b.v_empty = v.battery.empty_v;
  b.capacity_ah = v.battery.capacity_ah;
}

}  // namespace firmware::sim

#pragma once
// The simulated vehicle's parts built from the vehicle description, so the
// simulator flies the scanner, camera, autopilot and battery the flight image
// is configured for.
#include <functional>

#include "firmware/vehicle_description.hpp"
#include "hal/sim/camera/floor_renderer.hpp"
#include "hal/sim/emulators/asctec/asctec_emulator.hpp"
#include "hal/sim/laser/laser_scanner.hpp"
#include "hal/sim/vehicle/simulated_vehicle.hpp"

namespace firmware::sim {

// The URG as the simulator scans with it: every device step 0..768 a beam
// (as scan0 of the rendered datasets holds them), the requested steps
// measured, the description's mounting, ranges and mirrors. Noise: defaults.
hal::sim::laser::ScannerModel simulated_urg(const VehicleDescription& v);
// The downward camera's calibration (model, rate, mounting).
hal::replay::CameraCalibration simulated_camera(const VehicleDescription& v);
// A CTRL_INPUT as the simulated ARM7 reads it: decoded with the same
// scaling (drivers::asctec::from_ctrl_input) the image encodes with.
hal::sim::AttitudeTargets simulated_arm7_reads(const drivers::asctec::CtrlInput& c,
                                               const drivers::asctec::CommandScale& scale);
// The same for the AscTec emulator's accepted commands (hal::sim::world's
// AutopilotSetup::reads).
std::function<hal::sim::AttitudeTargets(const hal::sim::AsctecReceivedCommand&)> simulated_arm7(
    const drivers::asctec::CommandScale& scale);
// The battery's voltages and capacity into the simulated vehicle's.
void apply_battery(const VehicleDescription& v, hal::sim::BatteryParams& b);

}  // namespace firmware::sim

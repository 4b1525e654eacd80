#pragma once
// The simulated world under the real drivers, as the topology will wire it:
// the world steps, then each driver steps with step(0) at the same clock.
#include <cmath>
#include <memory>
#include <optional>
#include <vector>

#include "drivers/asctec/asctec_link.hpp"
#include "drivers/dronecan/dronecan_node.hpp"
#include "drivers/ueye/ueye_camera.hpp"
#include "drivers/urg/urg_driver.hpp"
#include "hal/posix/video/v4l2_video_device.hpp"
#include "firmware/sim/sim_description.hpp"
#include "firmware/vehicle_description.hpp"
#include "hal/sim/world/sim_world.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/virtual_clock.hpp"

namespace sim_world_test {

using hal::TimeNs;
using hal::kNsPerMs;
using hal::kNsPerS;
namespace world = hal::sim::world;

// A hold with walls only (no frames, pillars, clutter or plates): ranges to a
// wall are known in closed form.
// The flight image's vehicle: its scaling for the link and for the ARM7's reading.
inline const firmware::VehicleDescription& vehicle() { return firmware::builtin_vehicle(); }

// A world config whose ARM7 reads commands as the vehicle's encodes them.
inline world::SimWorldConfig world_config() {
  world::SimWorldConfig c;
  c.autopilot.reads = firmware::sim::simulated_arm7(vehicle().autopilot.scale);
  c.scanner.model = firmware::sim::simulated_urg(vehicle());
  const hal::replay::CameraCalibration cam = firmware::sim::simulated_camera(vehicle());
  c.camera.intrinsics = cam;
  c.camera.T_BC = cam.T_BS;
  return c;
}

inline world::SimWorldConfig bare_hold_config(std::uint64_t seed = 7) {
  world::SimWorldConfig c = world_config();
  c.seed = seed;
  c.hold.pillars = 0;
  c.hold.clutter = 0;
  c.hold.floor_plates = 0;
  c.hold.frame_spacing = 1e6;  // no web frames along the walls
  c.vehicle.hold.max = Eigen::Vector3d(20, 15, 6);
  c.start_x = 2.0;  // 2 m from the x = 0 wall
  c.start_y = 7.5;
  c.start_yaw = 3.14159265358979323846;  // facing it
  return c;
}

struct Rig {
  static constexpr TimeNs kStep = 1 * kNsPerMs;

  hal::VirtualClock clock{0};
  world::SimWorld world;
  // URG
  hal::SpscRing<msg::LaserScan> scans{16};
  std::unique_ptr<drivers::urg::UrgDriver> urg;
  // AscTec
  hal::SpscRing<msg::AttitudeSample> attitude{256};
  hal::SpscRing<msg::ImuSample> imu{256};
  hal::SpscRing<msg::HeightSample> height{256};
  hal::SpscRing<msg::BatteryVoltageSample> battery{64};
  hal::SpscRing<msg::RcSample> rc{64};
  hal::SpscRing<msg::FlightStateSample> flight{64};
  std::unique_ptr<drivers::asctec::AsctecLink> asctec;
  // Camera
  std::unique_ptr<hal::posix::V4l2VideoDevice> video;
  std::unique_ptr<drivers::ueye::UeyeCamera> camera;
  // DroneCAN
  std::unique_ptr<hal::sim::VirtualCanBus::Endpoint> can_ep;
  std::unique_ptr<drivers::dronecan::DronecanNode> node;

  struct Options {
    bool urg = true, asctec = true, camera = false, can = false;
  };

  explicit Rig(const world::SimWorldConfig& cfg, Options o) : world(cfg, clock) {
    if (o.urg) {
      drivers::urg::UrgDriverConfig u = firmware::urg_config(vehicle());
      u.path = world.urg_path();
      urg = std::make_unique<drivers::urg::UrgDriver>(world.urg_port(), clock, u, scans);
    }
    if (o.asctec) {
      drivers::asctec::AsctecLinkConfig a = firmware::asctec_config(vehicle());
      a.path = world.asctec_path();
      a.baud = world.asctec_baud();
      drivers::asctec::AsctecSinks s;
      s.attitude = &attitude;
      s.imu = &imu;
      s.height = &height;
      s.battery = &battery;
      s.rc = &rc;
      s.flight_state = &flight;
      asctec = std::make_unique<drivers::asctec::AsctecLink>(world.asctec_port(), clock, a, s);
    }
    if (o.camera) {
      video = std::make_unique<hal::posix::V4l2VideoDevice>(world.camera_syscalls());
      drivers::ueye::CameraConfig c;
      c.device_path = world.camera_path();
      camera = std::make_unique<drivers::ueye::UeyeCamera>(*video, clock, c);
    }
    if (o.can) {
      can_ep = world.can_endpoint();
      drivers::dronecan::NodeConfig n;
      n.interface_name = world.can_interface();
      node = std::make_unique<drivers::dronecan::DronecanNode>(*can_ep, clock, n);
    }
  }

  // One lockstep tick: the world to now, then every driver once.
  void tick() {
    world.step(clock.now() + kStep);
    if (urg) urg->step(0);
    if (asctec) asctec->step(0);
    if (camera) camera->step(0);
    if (node) node->step(0);
  }

  // Ticks for `d`; `each(now)` after every tick (commands, draining rings).
  template <typename F>
  void run_for(TimeNs d, F&& each) {
    const TimeNs end = clock.now() + d;
    while (clock.now() < end) {
      tick();
      each(clock.now());
    }
  }
  void run_for(TimeNs d) {
    run_for(d, [](TimeNs) {});
  }

  // The ARM7's stick commands at 50 Hz for `d` (every 20th tick).
  void command_for(TimeNs d, const drivers::asctec::AttitudeCommand& c) {
    int n = 0;
    run_for(d, [&](TimeNs) {
      if (n++ % 20 == 0) asctec->send_command(c);
    });
  }

  // Motor start (minimum thrust, yaw full negative, then neutral), then a
  // climb to about `z` metres on the truth's height (a P-D on thrust).
  void take_off(double z, TimeNs climb) {
    drivers::asctec::AttitudeCommand start;
    start.thrust = 0.0;
    start.yaw_rate_rad_s = -2047.0 / 460.37235;
    command_for(500 * kNsPerMs, start);
    command_for(200 * kNsPerMs, drivers::asctec::AttitudeCommand{});
    int n = 0;
    run_for(climb, [&](TimeNs) {
      if (n++ % 20 != 0) return;
      const hal::sim::TruthState& s = world.vehicle().truth();
      drivers::asctec::AttitudeCommand c;
      const double hover = world.vehicle().hover_fraction();
      c.thrust = std::clamp(hover + 0.15 * (z - s.position.z()) - 0.2 * s.velocity.z(), 0.0, 1.0);
      asctec->send_command(c);
    });
  }

  // Hover thrust at 50 Hz for `d`, with a roll of `roll` after `roll_after`; `each(now)` after every tick.
  template <typename F>
  void hover_for(TimeNs d, F&& each, double roll = 0.0, TimeNs roll_after = 0) {
    const TimeNs t0 = clock.now();
    int n = 0;
    run_for(d, [&](TimeNs now) {
      if (n++ % 20 == 0) {
        drivers::asctec::AttitudeCommand c;
        const hal::sim::TruthState& s = world.vehicle().truth();
        c.thrust = std::clamp(world.vehicle().hover_fraction() - 0.2 * s.velocity.z(), 0.0, 1.0);
        c.roll_rad = now - t0 >= roll_after ? roll : 0.0;
        asctec->send_command(c);
      }
      each(now);
    });
  }
};

template <typename T>
std::vector<T> drain(hal::SpscRing<T>& ring) {
  std::vector<T> out;
  T v;
  while (ring.try_pop(v)) out.push_back(v);
  return out;
}

}  // namespace sim_world_test

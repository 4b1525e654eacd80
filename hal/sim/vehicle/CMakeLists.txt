# The simulated vehicle and hold (rigid body, ARM7 attitude loop, battery,
# wind, walls). Depends on nothing of ours; Eigen only.
mav_library(mav_sim_vehicle SOURCES simulated_vehicle.cpp DEPS Eigen3::Eigen mav_kit)
# The error models of the vehicle's own sensors (autopilot IMU and attitude,
# pressure height, optical tracker), shared by firmware/sim and hal/sim/world.
mav_library(mav_sim_autopilot_sensors SOURCES autopilot_sensors.cpp DEPS mav_sim_vehicle mav_sim_laser mav_kit)

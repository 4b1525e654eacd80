# The simulated vehicle and hold (rigid body, ARM7 attitude loop, battery,
# wind, walls). Depends on nothing of ours; Eigen only.
mav_library(mav_sim_vehicle SOURCES simulated_vehicle.cpp DEPS Eigen3::Eigen mav_kit)

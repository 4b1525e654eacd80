# Failsafe: a pure function of (time, state, flags) with ordered actions.
mav_library(mav_control_failsafe SOURCES failsafe.cpp DEPS Eigen3::Eigen)

# Fault-tolerant fusion: the EKF, the per-source health rule, and the core the
# estimation loop runs (ordering by timestamp, lag for late samples). Platform-free.
mav_library(mav_fusion
  SOURCES fusion_filter.cpp source_health.cpp fusion_core.cpp laser_front_end.cpp
  DEPS Eigen3::Eigen mav_laser mav_kit)

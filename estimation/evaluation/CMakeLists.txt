# Evaluation of odometers against ground truth: TUM trajectories, association,
# the paper's Table 1 errors, ATE, drift, timing percentiles. Platform-free.
mav_library(mav_evaluation SOURCES trajectory.cpp metrics.cpp valid_time.cpp DEPS Eigen3::Eigen mav_kit)

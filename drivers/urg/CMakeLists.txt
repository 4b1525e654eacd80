# Hokuyo URG-04LX-UG01 over SCIP 2.0: the pure codec (fuzzed) and the driver.
mav_library(mav_urg_codec SOURCES scip_codec.cpp scan_clock.cpp DEPS mav_hal mav_kit)
mav_library(mav_urg SOURCES urg_driver.cpp DEPS mav_urg_codec mav_hal Threads::Threads)

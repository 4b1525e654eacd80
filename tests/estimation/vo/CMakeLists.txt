# Tests of estimation/vo: each stage against independently worked numbers, and
# the whole odometer on short rendered flights with known motion.
mav_library(mav_vo_testing
  SOURCES synthetic_floor.cpp odometer_sequence.cpp
  DEPS mav_vo)

mav_test(test_vo
  SOURCES
    floor_geometry_test.cpp
    planar_motion_test.cpp
    msac_test.cpp
    motion_filter_test.cpp
    grid_feature_tracker_test.cpp
    gyro_yaw_test.cpp
    image_health_test.cpp
    tilt_estimator_test.cpp
  DEPS mav_vo mav_vo_testing)

# Under qemu the program is about 190 s on a quiet core, 111 s of it the two
# turns on the spot (tagged [turn]); CI's slower cores took it past 300 s.
# Split in three, each ctest stays well inside its timeout and the two cores
# share them.
mav_test(test_vo_odometer
  SOURCES odometer_test.cpp turn_on_the_spot_test.cpp
  DEPS mav_vo mav_vo_testing
  ATOM_CASES "A turn on the spot*" "The tilt sigma is consistent*" "~[turn]")

# Host only: the benchmark may load a real floor photograph.
if(MAV_HAVE_IMGCODECS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/odometer_bench.cpp)
  mav_benchmark(bench_vo
    SOURCES odometer_bench.cpp
    DEPS mav_vo mav_vo_testing)
endif()

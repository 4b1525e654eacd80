mav_test(test_hal_replay
  SOURCES
    text_table_test.cpp
    interpolation_test.cpp
    angle_repair_test.cpp
    euroc_test.cpp
    euroc_sensor_streams_test.cpp
    sfly_test.cpp
  DEPS mav_replay)
# The real sFly 1LoopDown log, in the team's shared folder beside the checkout.
target_compile_definitions(test_hal_replay PRIVATE MAV_SFLY_DIR="${PROJECT_SOURCE_DIR}/../shared/data/sfly")

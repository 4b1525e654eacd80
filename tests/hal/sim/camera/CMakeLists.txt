mav_test(test_hal_sim_camera SOURCES floor_renderer_test.cpp synthetic_flight_test.cpp DEPS mav_sim_camera mav_opencv mav_sim_description)
target_compile_definitions(test_hal_sim_camera PRIVATE MAV_SFLY_DIR="${PROJECT_SOURCE_DIR}/../shared/data/sfly")

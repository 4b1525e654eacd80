mav_test(test_kit_camera SOURCES camera_model_test.cpp DEPS mav_kit_camera)

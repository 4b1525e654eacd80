mav_test(test_ueye SOURCES exposure_control_test.cpp ueye_camera_test.cpp DEPS mav_ueye mav_hal_video mav_emu_camera)

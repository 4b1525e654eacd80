# The kit's tests; test_kit_random also runs in the Atom build (through qemu),
# where it proves that the i686 image draws the host's bits.
mav_test(test_kit_random SOURCES random_test.cpp DEPS mav_kit)
mav_test(test_kit SOURCES angles_test.cpp result_test.cpp number_text_test.cpp resync_window_test.cpp command_line_test.cpp thread_guard_test.cpp DEPS mav_kit)
mav_test(test_kit_camera SOURCES camera_model_test.cpp DEPS mav_kit_camera)

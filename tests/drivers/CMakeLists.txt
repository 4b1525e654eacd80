mav_test(test_driver_thread SOURCES driver_thread_test.cpp DEPS Threads::Threads LABELS lockfree)
mav_subdirectories(urg asctec ueye dronecan mavlink)
mav_test(test_driver_status SOURCES driver_status_test.cpp DEPS mav_hal)

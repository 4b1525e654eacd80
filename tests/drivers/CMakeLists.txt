mav_test(test_driver_thread SOURCES driver_thread_test.cpp DEPS Threads::Threads LABELS lockfree)
mav_subdirectories(urg asctec ueye dronecan)

mav_test(test_ground_link SOURCES ground_link_test.cpp key_file_test.cpp DEPS mav_ground_link mav_topology)
mav_test(test_ground_link_udp_alloc SOURCES ground_link_udp_alloc_test.cpp
         DEPS mav_ground_link mav_hal_udp mav_test_allocation_counter)

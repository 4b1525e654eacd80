mav_test(test_hal_udp SOURCES udp_port_test.cpp DEPS mav_hal_udp)

mav_test(test_sim_serial_link SOURCES serial_link_test.cpp DEPS mav_sim_serial)
mav_test(test_sim_pty_bridge SOURCES pty_bridge_test.cpp
         DEPS mav_sim_pty_bridge mav_sim_serial mav_hal_serial mav_emu_urg mav_urg)

# The fake kernel CAN layer is a library: the DroneCAN tests run the node over
# the real SocketCAN backend on it too.
mav_library(mav_test_fake_can_kernel SOURCES fake_can_kernel.cpp DEPS mav_hal_can)
mav_test(test_hal_can SOURCES socket_can_bus_test.cpp DEPS mav_hal_can mav_test_fake_can_kernel)

// A file of the drivers layer that includes what a driver may: drivers'
// headers, the shared messages, hal's core and its device interfaces. It must
// compile with a driver library's include path.
#include "drivers/urg/urg_driver.hpp"
#include "hal/can_bus.hpp"
#include "hal/msg/laser_scan.hpp"
#include "hal/serial_port.hpp"
#include "hal/spsc_ring.hpp"

std::size_t layer_probe() { return sizeof(drivers::urg::UrgDriver) + sizeof(msg::LaserScan); }

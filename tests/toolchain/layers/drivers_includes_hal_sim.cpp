// A file of the drivers layer that includes a device emulator of hal/sim. It
// must not compile with a driver library's include path: a driver is written
// against hal's interfaces, and tests wire the emulator in.
#include "hal/sim/emulators/urg/urg_emulator.hpp"

std::size_t layer_probe() { return sizeof(hal::sim::UrgEmulator); }

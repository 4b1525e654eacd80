// A file of the estimation layer that includes a hal backend (the vehicle's
// clock). It must not compile with an estimation library's include path.
#include "hal/posix/monotonic_clock.hpp"

std::size_t layer_probe() { return sizeof(hal::posix::MonotonicClock); }

// A file of the estimation layer that includes a driver. ctest compiles it
// with the include path of mav_estimation_loop and passes only if the
// compiler cannot find the driver's header (toolchain/layers.cmake).
#include "drivers/urg/scip_codec.hpp"

std::size_t layer_probe() { return sizeof(drivers::urg::ScipDecoder); }

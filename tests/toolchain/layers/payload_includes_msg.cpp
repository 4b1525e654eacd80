// A payload file may include its own headers, hal/msg, hal/kit and hal's core.
#include "hal/msg/estimate.hpp"
#include "hal/kit/camera_model.hpp"
#include "hal/spsc_ring.hpp"
#include "payload/catalog/capture.hpp"

std::size_t layer_probe() { return sizeof(msg::VehicleEstimate) + sizeof(payload::catalog::CaptureRecord); }

// A file of the control layer that includes what control may: its own
// headers, the shared messages and hal's core. It must compile with a control
// library's include path (the rule forbids no more than it should).
#include "control/position/position_controller.hpp"
#include "hal/msg/estimate.hpp"
#include "hal/msg/setpoint.hpp"
#include "hal/spsc_ring.hpp"
#include "hal/time.hpp"

msg::AttitudeThrustSetpoint layer_probe(control::PositionController& c, const control::Reference& r,
                                        const msg::VehicleEstimate& e) {
  hal::SpscRing<msg::AttitudeThrustSetpoint> ring(4);
  ring.try_push(c.step(r, e, 0.005, true));
  msg::AttitudeThrustSetpoint out;
  ring.try_pop(out);
  return out;
}

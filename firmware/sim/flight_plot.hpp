#pragma once
// A PNG of a simulated flight: the hold seen from above with the plan and the
// flown path (x-y), and height against time (z vs t). OpenCV imgcodecs: host only.
#include <string>

#include "control/mission/mission.hpp"
#include "firmware/sim/sim_flight.hpp"

namespace firmware::sim {

// Returns false when the file could not be written.
bool write_flight_plot(const std::string& path, const control::Mission& mission, const FlightResult& result,
                       const SimFlightConfig& cfg);

}  // namespace firmware::sim

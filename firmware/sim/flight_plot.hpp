#pragma once
// A PNG of a simulated flight: the hold seen from above with the plan, the
// flown truth and the estimate (x-y), height against time (z vs t), the
// estimate's error against time and each fusion source's health, the flight
// phases shaded behind the time plots. OpenCV imgcodecs: host only.
//
// One plotter for both simulations: write_flight_plot(PlotInput) draws; fly_sim
// (FlightResult) and fly (the hardware-in-the-loop HilResult) fill a PlotInput.
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "control/mission/mission.hpp"
#include "control/mission/mission_executive.hpp"
#include "firmware/sim/sim_flight.hpp"
#include "hal/sim/vehicle/simulated_vehicle.hpp"

namespace firmware::sim {

struct PlotSample {
  double t = 0;  // [s] since the mission's start
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();
  control::FlightPhase phase = control::FlightPhase::idle;
  bool position_valid = false;
  // Bit i: estimation::fusion::Source i (source_bit).
  std::uint8_t sources_enabled = 0, sources_active = 0;
};

// A time span marked on the time plots (a fault: from t0 to t1, t1 < 0: to the end).
struct PlotSpan {
  double t0 = 0, t1 = -1;  // [s] since the mission's start
  std::string label;
};

struct PlotInput {
  std::string title;        // the top line (mission, seed, options, commit)
  std::string legend;       // under the x-y plot (outcome, tracking)
  std::string error_title;  // above the error plot (which estimator, its error)
  Eigen::Vector3d hold_min = Eigen::Vector3d::Zero(), hold_max = Eigen::Vector3d(20, 15, 12);
  double fence_margin = 0;
  double start_x = 0, start_y = 0;
  hal::TimeNs start_ns = 0;  // the events' clock at t = 0
  std::vector<PlotSample> samples;
  std::vector<control::MissionEvent> events;
  std::vector<hal::sim::Collision> collisions;
  std::vector<PlotSpan> spans;  // faults, marked above the time plots
  bool fusion = false;          // draw a health row per source (grey where disabled)
  std::string no_fusion_note;   // shown instead of the rows when !fusion
};

// Returns false when the file could not be written.
bool write_flight_plot(const std::string& path, const control::Mission& mission, const PlotInput& in);

// fly_sim's flight (the title: the estimator and seed).
PlotInput plot_input(const FlightResult& result, const SimFlightConfig& cfg);
bool write_flight_plot(const std::string& path, const control::Mission& mission, const FlightResult& result,
                       const SimFlightConfig& cfg);

}  // namespace firmware::sim

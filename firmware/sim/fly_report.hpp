#pragma once
// The report of a hardware-in-the-loop flight (the `fly` program): what the
// flight's outcome was, as an exit code, and the report folder's text files.
//
//   flight.csv    10 Hz: truth, estimate and reference pose, phase, the
//                 estimate's flags, each fusion source's in/out, battery
//   events.csv    every mission event (phases, waypoints, captures, failsafe)
//   captures.csv  the capture requests with the pose the images are tagged with
//   timing.txt    each lockstep step's wall time per run (p50, p99, max)
//   summary.txt   outcome, waypoints, failsafe, estimate error, contacts, landing,
//                 the catalog's counts
//   report.html   (with the camera) the surveyor's report: the hold from
//                 above with the plan, the flown path (truth), each image's
//                 footprint and marker, the captures' table, the sources'
//                 health over the flight (firmware/tools/survey_report.hpp);
//                 its PNGs in report_images/
//   catalog/      (with the camera) the image catalog: each capture request's
//                 rendered frame with its pose (payload/README.md), written by
//                 fly_hil itself
//
// Every number is printed with fixed decimals from the simulated flight only
// (no wall time in flight.csv, events.csv or captures.csv), so the same seed
// and options give byte-identical files. timing.txt and the summary's
// real-time factor are wall-clock measurements and differ between runs.
#include <string>

#include "control/mission/mission.hpp"
#include "firmware/sim/hil_flight.hpp"
#include "firmware/tools/survey_report.hpp"

namespace firmware::sim {

enum class FlyOutcome {
  completed,         // every waypoint reached, landed and disarmed, no failsafe beyond a warning, no contact
  failsafe_landing,  // landed and disarmed without contact, but the mission was not completed
  crashed,           // a wall, ceiling or hard floor contact
  did_not_land,      // no contact, but not on the floor, motors off and disarmed by the time limit
  refused,           // the mission or the start was refused before arming (nothing flew)
};
const char* to_string(FlyOutcome o);
// 0 completed, 3 failsafe landing, 4 crashed or did not land, 2 refused.
int exit_code(FlyOutcome o);
const char* exit_meaning(int code);

FlyOutcome classify(const control::Mission& mission, const HilResult& r);

// What the summary and plot title say about the run itself.
struct FlyRunInfo {
  std::string mission_name;  // the file's stem
  std::string mission_path;
  std::string options;       // the command line's options, as given
  std::uint64_t seed = 1;
  std::string git_revision;
};

std::string flight_csv(const HilResult& r);
std::string events_csv(const HilResult& r);
std::string captures_csv(const HilResult& r);
std::string timing_txt(const HilResult& r);
std::string summary_txt(const control::Mission& mission, const HilResult& r, const FlyRunInfo& info);

// Horizontal distance of the landing (truth at the end) from the mission's
// landing point (its last waypoint; the start when it has none) [m].
double landing_distance(const control::Mission& mission, const HilResult& r);

// Writes the five text files into dir (which must exist). Empty, or the file that failed.
std::string write_report_files(const std::string& dir, const control::Mission& mission, const HilResult& r,
                               const FlyRunInfo& info);

// The surveyor's report of a flight with a catalog (cfg.catalog_dir): the
// hold and the camera from cfg, the plan from the mission (the start, then
// each waypoint), the flown path and the sources' health from the 10 Hz
// samples after the start request, the captures from the catalog.
hal::kit::Result<tools::SurveyReport> survey_report(const control::Mission& mission, const HilResult& r,
                                                    const FlyRunInfo& info, const HilConfig& cfg);
// Writes dir/report.html and dir/report_images/ from it.
hal::kit::Status write_survey_report(const std::string& dir, const control::Mission& mission, const HilResult& r,
                                     const FlyRunInfo& info, const HilConfig& cfg);

}  // namespace firmware::sim

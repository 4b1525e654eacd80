#pragma once
// A revisit (issue 14): from an image of the catalog, the mission that flies
// back to where it was taken, or, for a close-up, to a chosen stand-off of
// the camera above the floor with the same floor point at the picture's
// centre, and takes a new picture there. The mission is validated as the
// flight image validates any (MissionExecutive::load: the hold's geofence,
// the minimum height, the speed limit) and written in our JSON format, which
// inspection-mav --mission and scripts/fly read.
//
// Back to the pose: the waypoint is the image's position and yaw. A
// stand-off H: the camera H m above the floor, the vehicle level, its yaw the
// image's, and its x-y such that the ray through the principal point meets
// the floor where the old image's did (the camera's mounting offset
// included).
#include <optional>
#include <string>

#include "control/mission/mission.hpp"
#include "control/mission/mission_executive.hpp"
#include "hal/kit/result.hpp"
#include "payload/catalog/floor_footprint.hpp"
#include "payload/catalog/image_catalog.hpp"

namespace firmware::tools {

struct RevisitOptions {
  std::optional<double> standoff;  // the camera's height above the floor [m]; none: the image's pose
  double hold_s = 2.0;             // at the waypoint before the capture [s]
  double speed = 0.5;              // cruise [m/s]
  control::ExecutiveConfig executive;  // what the mission is validated against (the image's defaults)
};

// The revisit's waypoint alone (the image's pose, or the stand-off's), in
// place and without allocating (the ground link plans a revisit in its step:
// firmware/ground_link/catalog_revisits.hpp); the hold, the capture and the
// yaw are set. False with `why` (a static text) when the stand-off is not a
// height > 0 or the camera's centre ray cannot meet the floor.
bool revisit_waypoint(const payload::catalog::CaptureRecord& image, const payload::catalog::DownCamera& camera,
                      const RevisitOptions& options, control::Waypoint& w, const char*& why) noexcept;

// The mission, or why not (invalid_argument: a stand-off the camera's ray
// cannot meet the floor from, or a mission the validation refuses, naming
// the item and field).
hal::kit::Result<control::Mission> revisit_mission(const payload::catalog::CatalogEntry& image,
                                                   const payload::catalog::DownCamera& camera,
                                                   const RevisitOptions& options);

// The mission as an "inspection-mav-mission" JSON file's text; `description`
// goes into its description field.
std::string mission_json(const control::Mission& mission, const std::string& description);

}  // namespace firmware::tools

#pragma once
// The vehicle's configuration as the flight image wires it: where the
// scanner sits, which of its steps the mirrors deflect to the floor, and the
// fusion built on that. One place, so the image, the simulation and the tools
// agree.
//
// The mirror rays' geometry (origin, direction, path inside the scanner) is
// the nominal design (the rendered datasets use the same: docs/datasets.md);
// measure it on the vehicle before trusting its heights (see firmware/README.md).
#include "drivers/urg/urg_driver.hpp"
#include "estimation/fusion/fusion_core.hpp"
#include "estimation/vo/ground_plane_odometer.hpp"
#include "hal/replay/dataset.hpp"

namespace firmware {

// The URG's configuration: steps 44..725 requested, mirrors at 44..80 and 689..725.
drivers::urg::UrgDriverConfig pelican_urg_config();

// The fusion for scans as that driver delivers them (beam 0 = the first
// requested step); the camera odometer is a source when `camera` is true.
estimation::fusion::FusionConfig pelican_fusion_config(const drivers::urg::UrgDriverConfig& urg, bool camera = false);

// Sets the fusion's laser side from a scanner calibration (scan0/sensor.yaml,
// or the simulated scanner's): its mounting and range limits, the beams
// between the mirror sectors for matching, and the mirror sectors for heights.
void apply_laser_calibration(const hal::replay::LaserCalibration& l, estimation::fusion::FusionConfig& c);
// The beams between the mirror sectors (inclusive), the ones that see walls.
void horizontal_beams(const hal::replay::LaserCalibration& l, int& first, int& last);

// The odometer's camera model from a calibration (EuRoC cam0/sensor.yaml).
estimation::vo::CameraModel camera_model_of(const hal::replay::CameraCalibration& c);

}  // namespace firmware

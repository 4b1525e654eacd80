#pragma once
// The EuRoC-style dataset folder of DESIGN.md ("Datasets"):
//   mav0/cam0/{data.csv, data/<t>.png, sensor.yaml}, mav0/attitude0/data.csv,
//   mav0/height0/data.csv, optional mav0/imu0/data.csv,
//   mav0/state_groundtruth_estimate0/data.csv, mav0/scan0/{sensor.yaml, data.csv},
//   mav0/tracker0/data.csv and mav0/baro0/data.csv.
// docs/datasets.md lists every column with its unit and frame.
#include <functional>
#include <string>

#include "hal/replay/dataset.hpp"

namespace hal::replay {

// `path` is the folder holding mav0/, or mav0/ itself.
kit::Result<Dataset> read_euroc(const std::string& path, const ReadOptions& options = {});

// Only the camera's sensor.yaml (for tests and tools).
kit::Result<CameraCalibration> read_camera_yaml(const std::string& file);

// Writes every stream of `d` under `path`/mav0 (folders created); scan0 when
// d.laser.present, tracker0 and baro0 when they hold samples. Images are
// written by the caller's `write_image(frame_index, absolute_path)`, which
// returns false on failure; frames' paths are ignored, the file names are
// <timestamp>.png. Returns an error naming the file that could not be written.
kit::Result<bool> write_euroc(const std::string& path, const Dataset& d,
                         const std::function<bool(std::size_t, const std::string&)>& write_image);

std::string camera_yaml(const CameraCalibration& c);

// Only the laser's scan0/sensor.yaml; `present` is true in what it returns.
kit::Result<LaserCalibration> read_laser_yaml(const std::string& file);
std::string laser_yaml(const LaserCalibration& c);

}  // namespace hal::replay

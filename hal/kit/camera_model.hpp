#pragma once
// The one camera model of the project: pinhole with radial-tangential
// (plumb-bob, OpenCV's k1 k2 p1 p2) distortion, on points (never whole
// images). The visual odometer, the dataset readers and the simulated camera
// all use it, so the image the simulator renders is the image the odometer
// undistorts. Normalised coordinates are (x/z, y/z) of a point in the camera
// frame S (OpenCV: x right, y down, z forward); pixels have (0, 0) at the
// centre of the top-left pixel.
#include <Eigen/Core>

namespace hal::kit {

struct CameraModel {
  double fu = 0.0, fv = 0.0, cu = 0.0, cv = 0.0;  // [px]
  double k1 = 0.0, k2 = 0.0, p1 = 0.0, p2 = 0.0;
  int width = 0, height = 0;                      // [px]
};

// Normalised undistorted -> normalised distorted.
Eigen::Vector2d distort_normalized(const CameraModel& cam, const Eigen::Vector2d& xn);

// Normalised distorted -> normalised undistorted, by Newton steps on the
// distortion map; converges in a few steps for the distortions of real
// lenses. Returns false if it did not converge (xn then holds the last
// iterate, or is untouched when the map was singular on the way).
bool undistort_normalized(const CameraModel& cam, const Eigen::Vector2d& xd, Eigen::Vector2d& xn);

// Pixel (distorted, as seen in the image) -> normalised undistorted.
bool pixel_to_normalized(const CameraModel& cam, const Eigen::Vector2d& px, Eigen::Vector2d& xn);

// Normalised undistorted -> pixel (distorted).
Eigen::Vector2d normalized_to_pixel(const CameraModel& cam, const Eigen::Vector2d& xn);

// A point in the camera frame -> pixel; false if it is not in front of the camera.
bool project(const CameraModel& cam, const Eigen::Vector3d& p_S, Eigen::Vector2d& px);

// Mean focal length, for converting image distances to floor distances.
inline double mean_focal(const CameraModel& cam) { return 0.5 * (cam.fu + cam.fv); }

// True if the model is usable (positive focal lengths and image size, finite values).
bool is_valid(const CameraModel& cam);

}  // namespace hal::kit

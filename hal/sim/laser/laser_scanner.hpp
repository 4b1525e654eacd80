#pragma once
// A simulated Hokuyo URG-04LX-UG01 on the vehicle: its steps (360/1024
// degrees, step 0 at -135 degrees) as beams, the requested ones measured, and
// two small mirrors at the ends of the field of view that deflect their
// sectors down to the floor for the height (mounting, steps, ranges and
// mirrors: the vehicle description, firmware/vehicles/pelican.yaml).
//
// One pose per scan (no motion during the sweep). A beam in the scan plane
// leaves the scanner at T_WB T_BL, along (cos a, sin a, 0) of the scanner's
// frame; a tilted vehicle tilts the plane, so beams meet the floor or the
// ceiling as they do on the vehicle. A mirror beam travels range_offset to
// its mirror, then along the deflected ray of its sector (the geometry of
// replay::MirrorBeams, the model estimation::laser::MirrorSector assumes);
// the scanner reports range_offset + the distance along that ray. No return
// (0 in the file, NaN in ScanRecord) outside the measured steps, beyond max
// range or under min range, at an incidence steeper than the grazing limit,
// and for random dropouts. Range noise: Gaussian, sigma = max(noise_floor,
// noise_fraction * r).
#include <cstdint>
#include <utility>

#include <Eigen/Geometry>

#include "hal/replay/dataset.hpp"
#include "hal/sim/laser/cargo_hold.hpp"

namespace hal::sim::laser {

struct ScannerNoise {
  double noise_floor = 0.01;     // [m]
  double noise_fraction = 0.01;  // of the range
  double grazing_limit_deg = 80; // no return when the beam meets the surface further than this from its normal
  double dropout = 0.001;        // probability of a lost return per beam
};

// The scanner as it sits on the vehicle: built from the vehicle description
// (firmware::sim::simulated_urg), so the simulation flies the scanner the
// flight image configures.
struct ScannerModel {
  replay::LaserCalibration calibration;  // what scan0/sensor.yaml says
  int first_measured = 0, last_measured = -1;  // the beams that return at all (the requested steps)
  ScannerNoise noise;
};

class LaserScanner {
 public:
  explicit LaserScanner(ScannerModel model) : model_(std::move(model)) {}

  // Noise-free range of one beam as reported (mirror path included), or NaN
  // for no return (every cut-off but the random dropout applies).
  double exact_range(const CargoHold& hold, const Eigen::Isometry3d& T_WB, int beam) const;

  // One scan with noise and dropouts drawn from `noise_seed` (so each scan is
  // reproducible on its own).
  replay::ScanRecord scan(const CargoHold& hold, TimeNs t, const Eigen::Isometry3d& T_WB,
                          std::uint64_t noise_seed) const;

  const ScannerModel& model() const { return model_; }

 private:
  ScannerModel model_;
};

}  // namespace hal::sim::laser

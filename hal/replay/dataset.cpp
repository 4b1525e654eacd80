#include "hal/replay/dataset.hpp"

#include <filesystem>

#include "hal/replay/euroc.hpp"
#include "hal/replay/sfly.hpp"

namespace hal::replay {

kit::Result<Dataset> load_dataset(const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(path)) return ReadError{path, 0, "not a folder"};
  if (fs::is_directory(fs::path(path) / "mav0") || fs::is_directory(fs::path(path) / "cam0")) return read_euroc(path);
  for (const auto& e : fs::directory_iterator(path)) {
    const std::string name = e.path().filename().string();
    if (name.rfind("imu_", 0) == 0) return read_sfly(path);
  }
  return ReadError{path, 0, "neither an EuRoC folder (mav0/) nor an sFly folder (imu_<seq>.txt)"};
}

}  // namespace hal::replay

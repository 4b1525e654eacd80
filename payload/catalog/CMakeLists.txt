# The crash-safe image catalog (PGM files + SQLite in WAL mode), its capture
# worker thread and the queries (mission, near a pose, covering a floor point).
mav_library(mav_catalog SOURCES crc32.cpp pgm.cpp image_catalog.cpp floor_footprint.cpp capture_worker.cpp
  DEPS mav_kit mav_kit_camera mav_sqlite3 Eigen3::Eigen Threads::Threads)

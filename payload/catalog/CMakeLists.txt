# The crash-safe image catalog (PGM files + SQLite in WAL mode), its capture
# worker thread and the queries (mission, near a pose, covering a point of the floor or a wall).
mav_library(mav_catalog SOURCES crc32.cpp pgm.cpp image_catalog.cpp floor_footprint.cpp hold_footprint.cpp capture_worker.cpp pose_history.cpp png.cpp
  DEPS mav_kit mav_kit_camera mav_sqlite3 Eigen3::Eigen Threads::Threads)
# 64-bit file offsets on the i686 image too: readdir() and fstatvfs() of a
# 32-bit program fail with EOVERFLOW on a file system whose directory offsets
# or block counts do not fit 32 bits (this machine's, under qemu).
target_compile_definitions(mav_catalog PRIVATE _FILE_OFFSET_BITS=64)

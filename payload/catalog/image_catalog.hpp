#pragma once
// The image catalog: one folder per vehicle (or per flight) holding
//   catalog.db            SQLite, WAL mode: one row per capture (the pose,
//                         its covariance, the sources, time, camera, mission)
//   images/<id>.pgm       the pixels, lossless (pgm.hpp), CRC-32 in the row
//   writer.lock           flock'ed by the one process that writes
//
// Crash-safe by the order of a store: the image is written to
// images/<id>.pgm.tmp, fsync'ed, renamed to images/<id>.pgm, the folder
// fsync'ed, and only then the row is committed (synchronous=FULL: a store
// that returned is on the disk). A crash at any point leaves either a
// committed row whose file is whole, or a file without a row. Opening for
// writing removes those leftovers (*.tmp and image files without a row) and
// says how many in open_report(); opening read-only only reports them.
//
// Single writer: one thread of one process calls store() (the capture
// worker); a second writer process is refused at open. Readers (the
// mav-catalog tool) open read-only at any time.
//
// A capture that the file system has no room for is refused with
// Errc::unavailable: the write failed with ENOSPC, EFBIG or EDQUOT, SQLite
// reported SQLITE_FULL, or it would leave less than `reserve_bytes` free
// (the room kept for the estimator log on the same partition).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "hal/kit/result.hpp"
#include "payload/catalog/capture.hpp"
#include "payload/catalog/floor_footprint.hpp"
#include "payload/catalog/hold_footprint.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace payload::catalog {

enum class OpenMode : std::uint8_t { write, read_only };

// The steps of a store, in order; a probe called after each lets a test stop
// the writer exactly there.
enum class StoreStep : std::uint8_t { temp_written, temp_synced, renamed, folder_synced, committed };
using StoreProbe = void (*)(StoreStep step, void* context);

struct CatalogOptions {
  std::uint64_t reserve_bytes = 16u << 20;  // free space a store must leave [bytes]
  StoreProbe probe = nullptr;               // tests only
  void* probe_context = nullptr;
};

// What open() found in the folder.
struct OpenReport {
  std::uint32_t rows = 0;
  std::uint32_t temp_files = 0;          // *.tmp: stores cut before their rename
  std::uint32_t orphan_images = 0;       // image files without a row: stores cut before their commit
  std::uint32_t rows_without_image = 0;  // never made by store(); counted if someone deleted files
  bool removed = false;                  // write mode: the temp files and orphans were deleted
  std::vector<std::string> orphan_files;             // names under images/
  std::vector<std::int64_t> ids_without_image;
};

struct CatalogEntry {
  std::int64_t id = 0;
  std::string file;  // relative to the catalog folder: images/<id>.pgm
  std::uint32_t crc32 = 0;
  std::uint64_t bytes = 0;  // of the file
  std::uint32_t width = 0, height = 0;
  CaptureRecord record;
  double distance = 0.0;  // near(): from the query point [m]
};

// One image checked against its row.
struct EntryCheck {
  std::int64_t id = 0;
  bool ok = false;
  std::string problem;  // empty when ok
};

class ImageCatalog {
 public:
  static hal::kit::Result<std::unique_ptr<ImageCatalog>> open(const std::string& folder, OpenMode mode,
                                                              const CatalogOptions& options = {});
  ~ImageCatalog();
  ImageCatalog(const ImageCatalog&) = delete;
  ImageCatalog& operator=(const ImageCatalog&) = delete;

  const OpenReport& open_report() const noexcept { return report_; }
  const std::string& folder() const noexcept { return folder_; }
  std::int64_t next_id() const noexcept { return next_id_; }

  // Stores one capture (write mode); returns its id. Makes no heap
  // allocation on success (the statement is prepared at open).
  hal::kit::Result<std::int64_t> store(const CaptureRecord& record, const GreyImageView& image);

  // Every row of a mission (every row when mission is empty), by id.
  hal::kit::Result<std::vector<CatalogEntry>> list(std::string_view mission = {}) const;
  // Rows whose position is within radius of p, nearest first.
  hal::kit::Result<std::vector<CatalogEntry>> near(const Eigen::Vector3d& p, double radius) const;
  // Rows whose image shows the floor point (x, y, 0), by id (floor_footprint.hpp).
  hal::kit::Result<std::vector<CatalogEntry>> covering(const Eigen::Vector2d& floor_point,
                                                       const DownCamera& camera) const;
  // Rows whose image shows the point `at` of a surface of the hold (the
  // floor, a wall, the ceiling: hold_footprint.hpp), by id; a point off the
  // surface's face is refused.
  hal::kit::Result<std::vector<CatalogEntry>> covering(Surface surface, const Eigen::Vector2d& at, const DownCamera& camera,
                                                       const HoldBox& hold) const;
  // Reads an entry's file back: size, CRC-32 and PGM header against the row.
  EntryCheck check(const CatalogEntry& entry) const;

 private:
  ImageCatalog() = default;
  hal::kit::Status prepare(OpenMode mode);
  hal::kit::Status scan_images(OpenMode mode);
  hal::kit::Result<std::vector<CatalogEntry>> select(const char* where_and_order,
                                                     std::string_view mission, const double* box) const;
  hal::kit::Error sql_error(const char* what) const;
  void probe(StoreStep step) const {
    if (options_.probe != nullptr) options_.probe(step, options_.probe_context);
  }

  std::string folder_;
  CatalogOptions options_;
  OpenReport report_;
  sqlite3* db_ = nullptr;
  sqlite3_stmt* insert_ = nullptr;
  int images_fd_ = -1;  // images/, for fsync after a rename
  int lock_fd_ = -1;
  std::int64_t next_id_ = 1;
  // The paths store() writes, formatted in place (no allocation).
  std::array<char, 4096> temp_path_{};
  std::array<char, 4096> final_path_{};
  std::array<char, 32> file_name_{};
};

}  // namespace payload::catalog

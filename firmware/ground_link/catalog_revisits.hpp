#pragma once
// The ground link's returns to a captured image (MAV_CMD_USER_1,
// GroundLink's kCmdRevisitImage) over the image catalog: the catalog's rows
// are read once, at construction (the image's start-up), into a table sized
// for them and `room` more; each capture stored during the flight is added
// (add(), from the thread that steps the link). plan() then builds the
// mission `mav-catalog revisit` builds (firmware/tools/revisit.hpp: the same
// waypoint, take-off to its height, land at the end) without reading the
// disk or allocating; the ground link validates it like any upload.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/ground_link/ground_link.hpp"
#include "firmware/tools/revisit.hpp"
#include "hal/kit/result.hpp"
#include "payload/catalog/capture.hpp"
#include "payload/catalog/floor_footprint.hpp"

namespace firmware {

class CatalogRevisits final : public RevisitPlanner {
 public:
  // The catalog folder's rows, or why it cannot be read (ImageCatalog's
  // read-only open: the folder must hold a catalog).
  static hal::kit::Result<CatalogRevisits> open(const std::string& folder, const payload::catalog::DownCamera& camera,
                                                tools::RevisitOptions options = {}, std::size_t room = 4096);

  // A capture stored after start-up. False when the table is full (counted).
  bool add(std::int64_t id, const payload::catalog::CaptureRecord& record) noexcept;
  RevisitOutcome plan(std::int64_t id, double standoff, control::Mission& out, char* why,
                      std::size_t why_size) noexcept override;

  std::size_t images() const noexcept { return rows_.size(); }
  std::uint64_t dropped() const noexcept { return dropped_; }

 private:
  struct Row {
    std::int64_t id = 0;
    payload::catalog::CaptureRecord record;
  };
  CatalogRevisits(const payload::catalog::DownCamera& camera, const tools::RevisitOptions& options)
      : camera_(camera), options_(options) {}
  payload::catalog::DownCamera camera_;
  tools::RevisitOptions options_;
  std::vector<Row> rows_;  // by id (the catalog's order; add() appends larger ones)
  std::uint64_t dropped_ = 0;
};

}  // namespace firmware

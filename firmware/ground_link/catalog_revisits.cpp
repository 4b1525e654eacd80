#include "firmware/ground_link/catalog_revisits.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "payload/catalog/image_catalog.hpp"

namespace firmware {

namespace cat = payload::catalog;

hal::kit::Result<CatalogRevisits> CatalogRevisits::open(const std::string& folder, const cat::DownCamera& camera,
                                                        tools::RevisitOptions options, std::size_t room) {
  auto catalog = cat::ImageCatalog::open(folder, cat::OpenMode::read_only);
  if (!catalog) return catalog.error();
  auto rows = (*catalog)->list();
  if (!rows) return rows.error();
  CatalogRevisits r(camera, options);
  r.rows_.reserve(rows->size() + room);
  for (const cat::CatalogEntry& e : *rows) r.rows_.push_back({e.id, e.record});
  return r;
}

bool CatalogRevisits::add(std::int64_t id, const cat::CaptureRecord& record) noexcept {
  if (rows_.size() == rows_.capacity()) {
    ++dropped_;
    return false;
  }
  rows_.push_back({id, record});
  return true;
}

RevisitOutcome CatalogRevisits::plan(std::int64_t id, double standoff, control::Mission& out, char* why,
                                     std::size_t why_size) noexcept {
  const auto it = std::find_if(rows_.begin(), rows_.end(), [id](const Row& r) { return r.id == id; });
  if (it == rows_.end()) return RevisitOutcome::unknown_image;
  tools::RevisitOptions o = options_;
  if (!std::isnan(standoff)) o.standoff = standoff;
  control::Waypoint w;
  const char* bad = "";
  if (!tools::revisit_waypoint(it->record, camera_, o, w, bad)) {
    std::snprintf(why, why_size, "%s", bad);
    return RevisitOutcome::invalid;
  }
  out.takeoff_height = w.z;  // as revisit_mission: straight up to the picture's height, then across
  out.speed = o.speed;
  out.land = true;
  out.waypoints.clear();
  out.waypoints.push_back(w);  // the ground link reserved them: no allocation
  return RevisitOutcome::planned;
}

}  // namespace firmware

#include "payload/catalog/image_catalog.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <sqlite3.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include "payload/catalog/crc32.hpp"
#include "payload/catalog/pgm.hpp"

namespace payload::catalog {

using hal::kit::Errc;
using hal::kit::Error;
using hal::kit::Result;
using hal::kit::Status;

namespace {

constexpr int kSchemaVersion = 1;

// The row, in the order every SELECT reads it (read_entry) and INSERT binds it.
constexpr const char* kColumns =
    "id, file, crc32, bytes, width, height, t_ns, wall_ns, x, y, z, roll, pitch, yaw, "
    "c_xx, c_xy, c_xz, c_xyaw, c_yy, c_yz, c_yyaw, c_zz, c_zyaw, c_yawyaw, position_valid, "
    "sources, camera, exposure_ns, gain, sequence, mission, item";

constexpr const char* kSchema =
    "CREATE TABLE IF NOT EXISTS captures ("
    " id INTEGER PRIMARY KEY,"
    " file TEXT NOT NULL UNIQUE,"           // images/<id>.pgm
    " crc32 INTEGER NOT NULL,"              // CRC-32 of the file's bytes
    " bytes INTEGER NOT NULL,"              // the file's size
    " width INTEGER NOT NULL, height INTEGER NOT NULL,"
    " t_ns INTEGER NOT NULL,"               // exposure time, vehicle monotonic clock [ns]
    " wall_ns INTEGER NOT NULL,"            // UTC [ns], 0 when unknown
    " x REAL NOT NULL, y REAL NOT NULL, z REAL NOT NULL,"            // body origin in W [m]
    " roll REAL NOT NULL, pitch REAL NOT NULL, yaw REAL NOT NULL,"   // [rad], R = Rz Ry Rx
    // covariance of (x, y, z, yaw), upper triangle
    " c_xx REAL NOT NULL, c_xy REAL NOT NULL, c_xz REAL NOT NULL, c_xyaw REAL NOT NULL,"
    " c_yy REAL NOT NULL, c_yz REAL NOT NULL, c_yyaw REAL NOT NULL,"
    " c_zz REAL NOT NULL, c_zyaw REAL NOT NULL, c_yawyaw REAL NOT NULL,"
    " position_valid INTEGER NOT NULL,"
    " sources TEXT NOT NULL,"               // fusion sources in use, comma separated
    " camera TEXT NOT NULL, exposure_ns INTEGER NOT NULL, gain INTEGER NOT NULL, sequence INTEGER NOT NULL,"
    " mission TEXT NOT NULL, item INTEGER NOT NULL);"
    "CREATE INDEX IF NOT EXISTS captures_by_mission ON captures(mission, item);";

constexpr int kCovIndex[10][2] = {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {1, 1}, {1, 2}, {1, 3}, {2, 2}, {2, 3}, {3, 3}};

bool no_space_errno(int e) { return e == ENOSPC || e == EFBIG || e == EDQUOT; }

Error errno_error(int e, std::string_view what, const char* path) {
  char reason[160];
  if (no_space_errno(e)) {
    std::snprintf(reason, sizeof reason, "no space for the capture: %.40s: %s (%s)", what.data(), std::strerror(e),
                  e == ENOSPC ? "ENOSPC" : e == EFBIG ? "EFBIG" : "EDQUOT");
    return Error(Errc::unavailable, path, 0, reason);
  }
  std::snprintf(reason, sizeof reason, "%.40s: %s", what.data(), std::strerror(e));
  return Error(Errc::io, path, 0, reason);
}

bool write_all(int fd, const void* data, std::size_t size, int& err) {
  const auto* p = static_cast<const std::uint8_t*>(data);
  while (size > 0) {
    const ssize_t n = ::write(fd, p, size);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      return false;
    }
    if (n == 0) {  // no progress and no errno: treat as a full disk, as the kernel means it
      err = ENOSPC;
      return false;
    }
    p += n;
    size -= static_cast<std::size_t>(n);
  }
  return true;
}

// "0000000042.pgm" -> 42; anything else -> nullopt.
std::optional<std::int64_t> image_id(const char* name) {
  std::size_t n = std::strlen(name);
  if (n != 14 || std::strcmp(name + 10, ".pgm") != 0) return std::nullopt;
  std::int64_t v = 0;
  for (int i = 0; i < 10; ++i) {
    if (name[i] < '0' || name[i] > '9') return std::nullopt;
    v = v * 10 + (name[i] - '0');
  }
  return v;
}

bool ends_with(const char* s, const char* suffix) {
  const std::size_t n = std::strlen(s), m = std::strlen(suffix);
  return n >= m && std::strcmp(s + n - m, suffix) == 0;
}

template <std::size_t N>
void read_text(sqlite3_stmt* st, int col, FixedText<N>& out) {
  const auto* t = reinterpret_cast<const char*>(sqlite3_column_text(st, col));
  const int n = sqlite3_column_bytes(st, col);
  // A row not made by store() may hold a longer text: it is cut here (reading only).
  const std::string_view v(t == nullptr ? "" : t, static_cast<std::size_t>(std::min<int>(n, static_cast<int>(N - 1))));
  (void)out.assign(v);
}

CatalogEntry read_entry(sqlite3_stmt* st) {
  CatalogEntry e;
  int c = 0;
  e.id = sqlite3_column_int64(st, c++);
  const auto* f = reinterpret_cast<const char*>(sqlite3_column_text(st, c++));
  e.file = f == nullptr ? "" : f;
  e.crc32 = static_cast<std::uint32_t>(sqlite3_column_int64(st, c++));
  e.bytes = static_cast<std::uint64_t>(sqlite3_column_int64(st, c++));
  e.width = static_cast<std::uint32_t>(sqlite3_column_int64(st, c++));
  e.height = static_cast<std::uint32_t>(sqlite3_column_int64(st, c++));
  CaptureRecord& r = e.record;
  r.t = sqlite3_column_int64(st, c++);
  r.wall_ns = sqlite3_column_int64(st, c++);
  for (int i = 0; i < 3; ++i) r.position[i] = sqlite3_column_double(st, c++);
  r.roll = sqlite3_column_double(st, c++);
  r.pitch = sqlite3_column_double(st, c++);
  r.yaw = sqlite3_column_double(st, c++);
  for (const auto& ij : kCovIndex) {
    const double v = sqlite3_column_double(st, c++);
    r.covariance(ij[0], ij[1]) = v;
    r.covariance(ij[1], ij[0]) = v;
  }
  r.position_valid = sqlite3_column_int(st, c++) != 0;
  read_text(st, c++, r.sources);
  read_text(st, c++, r.camera);
  r.exposure_ns = sqlite3_column_int64(st, c++);
  r.gain = sqlite3_column_int(st, c++);
  r.sequence = static_cast<std::uint32_t>(sqlite3_column_int64(st, c++));
  read_text(st, c++, r.mission);
  r.item = sqlite3_column_int(st, c++);
  return e;
}

// Finalizes a statement whatever happens.
struct Statement {
  sqlite3_stmt* st = nullptr;
  ~Statement() { sqlite3_finalize(st); }
};

}  // namespace

Error ImageCatalog::sql_error(const char* what) const {
  char reason[200];
  const int code = db_ != nullptr ? sqlite3_extended_errcode(db_) : SQLITE_ERROR;
  std::snprintf(reason, sizeof reason, "%s: %s (SQLite %d)", what, db_ != nullptr ? sqlite3_errmsg(db_) : "no database",
                code);
  if ((code & 0xFF) == SQLITE_FULL) {
    char full[240];
    std::snprintf(full, sizeof full, "no space for the capture: %.200s", reason);
    return Error(Errc::unavailable, "catalog.db", 0, full);
  }
  return Error(Errc::io, "catalog.db", 0, reason);
}

Result<std::unique_ptr<ImageCatalog>> ImageCatalog::open(const std::string& folder, OpenMode mode,
                                                        const CatalogOptions& options) {
  std::unique_ptr<ImageCatalog> c(new ImageCatalog());
  c->folder_ = folder;
  c->options_ = options;
  const std::string images = folder + "/images";
  const std::string db_path = folder + "/catalog.db";
  if (mode == OpenMode::write) {
    for (const std::string& d : {folder, images}) {
      if (::mkdir(d.c_str(), 0755) != 0 && errno != EEXIST) return errno_error(errno, "cannot make the folder", d.c_str());
    }
    const std::string lock = folder + "/writer.lock";
    c->lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (c->lock_fd_ < 0) return errno_error(errno, "cannot open the writer lock", lock.c_str());
    if (::flock(c->lock_fd_, LOCK_EX | LOCK_NB) != 0) {
      return Error(Errc::failed_precondition, folder, 0, "another process is writing this catalog (writer.lock is held)");
    }
  } else {
    struct stat st {};
    if (::stat(db_path.c_str(), &st) != 0) {
      return Error(Errc::not_found, folder, 0, "not an image catalog (no catalog.db in it)");
    }
  }
  c->images_fd_ = ::open(images.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (c->images_fd_ < 0) return errno_error(errno, "cannot open the images folder", images.c_str());

  const int flags = (mode == OpenMode::write ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE : SQLITE_OPEN_READONLY) |
                    SQLITE_OPEN_NOMUTEX;
  if (sqlite3_open_v2(db_path.c_str(), &c->db_, flags, nullptr) != SQLITE_OK) return c->sql_error("cannot open");
  if (Status s = c->prepare(mode); !s) return s.error();
  if (Status s = c->scan_images(mode); !s) return s.error();

  if (mode == OpenMode::write) {
    const int n1 = std::snprintf(c->temp_path_.data(), c->temp_path_.size(), "%s/0000000000.pgm.tmp", images.c_str());
    if (n1 <= 0 || static_cast<std::size_t>(n1) >= c->temp_path_.size()) {
      return Error(Errc::invalid_argument, folder, 0, "catalog folder path too long");
    }
  }
  return c;
}

Status ImageCatalog::prepare(OpenMode mode) {
  sqlite3_busy_timeout(db_, 2000);
  if (mode == OpenMode::write) {
    // WAL: a commit appends to catalog.db-wal, readers never block the
    // writer; FULL: the WAL is fsync'ed at each commit.
    Statement st;
    if (sqlite3_prepare_v2(db_, "PRAGMA journal_mode=WAL", -1, &st.st, nullptr) != SQLITE_OK ||
        sqlite3_step(st.st) != SQLITE_ROW) {
      return sql_error("cannot switch to WAL mode");
    }
    const auto* jm = reinterpret_cast<const char*>(sqlite3_column_text(st.st, 0));
    if (jm == nullptr || std::strcmp(jm, "wal") != 0) {
      return Error(Errc::io, "catalog.db", 0, "the file system does not allow WAL mode");
    }
    char* err = nullptr;
    if (sqlite3_exec(db_, "PRAGMA synchronous=FULL", nullptr, nullptr, &err) != SQLITE_OK) {
      sqlite3_free(err);
      return sql_error("cannot set synchronous=FULL");
    }
  }
  int version = -1;
  {
    Statement st;
    if (sqlite3_prepare_v2(db_, "PRAGMA user_version", -1, &st.st, nullptr) != SQLITE_OK ||
        sqlite3_step(st.st) != SQLITE_ROW) {
      return sql_error("cannot read the schema version");
    }
    version = sqlite3_column_int(st.st, 0);
  }
  if (version != 0 && version != kSchemaVersion) {
    char reason[100];
    std::snprintf(reason, sizeof reason, "schema version %d, this program reads %d", version, kSchemaVersion);
    return Error(Errc::invalid_data, "catalog.db", 0, reason);
  }
  if (mode == OpenMode::write) {
    if (version == 0) {
      char sql[2048];
      std::snprintf(sql, sizeof sql, "BEGIN; %s PRAGMA user_version=%d; COMMIT;", kSchema, kSchemaVersion);
      char* err = nullptr;
      if (sqlite3_exec(db_, sql, nullptr, nullptr, &err) != SQLITE_OK) {
        sqlite3_free(err);
        return sql_error("cannot create the table");
      }
    }
    char sql[1024];
    std::snprintf(sql, sizeof sql, "INSERT INTO captures (%s) VALUES (?%s)", kColumns,
                  ",?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?");
    if (sqlite3_prepare_v3(db_, sql, -1, SQLITE_PREPARE_PERSISTENT, &insert_, nullptr) != SQLITE_OK) {
      return sql_error("cannot prepare the insert");
    }
  } else if (version == 0) {
    return Error(Errc::invalid_data, "catalog.db", 0, "no captures table (not written by this program)");
  }
  return {};
}

Status ImageCatalog::scan_images(OpenMode mode) {
  // The rows' ids and files.
  std::set<std::int64_t> row_ids;
  std::int64_t max_id = 0;
  {
    Statement st;
    if (sqlite3_prepare_v2(db_, "SELECT id FROM captures", -1, &st.st, nullptr) != SQLITE_OK) {
      return sql_error("cannot read the rows");
    }
    int rc = 0;
    while ((rc = sqlite3_step(st.st)) == SQLITE_ROW) {
      const std::int64_t id = sqlite3_column_int64(st.st, 0);
      row_ids.insert(id);
      max_id = std::max(max_id, id);
    }
    if (rc != SQLITE_DONE) return sql_error("cannot read the rows");
  }
  report_.rows = static_cast<std::uint32_t>(row_ids.size());
  // The files.
  const int dup = ::dup(images_fd_);
  if (dup < 0) return errno_error(errno, "cannot read the images folder", "images");
  DIR* dir = ::fdopendir(dup);
  if (dir == nullptr) {
    ::close(dup);
    return errno_error(errno, "cannot read the images folder", "images");
  }
  std::set<std::int64_t> file_ids;
  std::vector<std::string> leftovers;
  for (;;) {
    errno = 0;
    const dirent* d = ::readdir(dir);
    if (d == nullptr) {
      if (errno != 0) {
        const int e = errno;
        ::closedir(dir);
        return errno_error(e, "cannot read the images folder", "images");
      }
      break;
    }
    const char* name = d->d_name;
    if (std::strcmp(name, ".") == 0 || std::strcmp(name, "..") == 0) continue;
    if (ends_with(name, ".pgm.tmp")) {
      ++report_.temp_files;
      leftovers.emplace_back(name);
      continue;
    }
    const auto id = image_id(name);
    if (!id) continue;  // not ours: left alone
    file_ids.insert(*id);
    if (row_ids.count(*id) == 0) {
      ++report_.orphan_images;
      report_.orphan_files.emplace_back(name);
      leftovers.emplace_back(name);
    }
  }
  ::closedir(dir);
  for (const std::int64_t id : row_ids) {
    if (file_ids.count(id) == 0) {
      ++report_.rows_without_image;
      report_.ids_without_image.push_back(id);
    }
  }
  if (mode == OpenMode::write && !leftovers.empty()) {
    for (const std::string& name : leftovers) {
      if (::unlinkat(images_fd_, name.c_str(), 0) != 0 && errno != ENOENT) {
        return errno_error(errno, "cannot remove a leftover image", name.c_str());
      }
    }
    if (::fsync(images_fd_) != 0) return errno_error(errno, "cannot sync the images folder", "images");
    report_.removed = true;
  }
  // Ids of rows whose file went missing are not reused either.
  next_id_ = max_id + 1;
  return {};
}

ImageCatalog::~ImageCatalog() {
  sqlite3_finalize(insert_);
  sqlite3_close(db_);
  if (images_fd_ >= 0) ::close(images_fd_);
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

Result<std::int64_t> ImageCatalog::store(const CaptureRecord& r, const GreyImageView& img) {
  if (insert_ == nullptr) return Error(Errc::failed_precondition, folder_, 0, "catalog opened read-only");
  if (img.data == nullptr || img.width == 0 || img.height == 0 || img.stride < img.width) {
    return Error(Errc::invalid_argument, "capture image is empty or its stride is shorter than a row");
  }
  if (!r.position.allFinite() || !std::isfinite(r.roll) || !std::isfinite(r.pitch) || !std::isfinite(r.yaw) ||
      !r.covariance.allFinite()) {
    return Error(Errc::invalid_argument, "capture pose or covariance is not finite");
  }
  const std::int64_t id = next_id_;
  if (id > 9999999999LL) return Error(Errc::failed_precondition, folder_, 0, "catalog is full (ten-digit ids used up)");
  char header[kPgmHeaderCapacity];
  const std::size_t header_len = pgm_header(img.width, img.height, header, sizeof header);
  const std::uint64_t bytes = header_len + static_cast<std::uint64_t>(img.width) * img.height;

  // Room: refuse before writing what would eat into the reserve.
  struct statvfs vfs {};
  if (::fstatvfs(images_fd_, &vfs) != 0) return errno_error(errno, "cannot see the free space", folder_.c_str());
  {
    const std::uint64_t free_bytes = static_cast<std::uint64_t>(vfs.f_bavail) * vfs.f_frsize;
    if (free_bytes < bytes + options_.reserve_bytes) {
      char reason[200];
      std::snprintf(reason, sizeof reason,
                    "no space for the capture: %" PRIu64 " bytes free, it needs %" PRIu64 " and %" PRIu64
                    " are kept free",
                    free_bytes, bytes, options_.reserve_bytes);
      return Error(Errc::unavailable, folder_, 0, reason);
    }
  }

  // The file names, in place.
  std::snprintf(file_name_.data(), file_name_.size(), "%010" PRId64 ".pgm", id);
  const std::size_t images_len = folder_.size() + 8;  // "<folder>/images/"
  std::snprintf(temp_path_.data() + images_len, temp_path_.size() - images_len, "%s.tmp", file_name_.data());
  std::memcpy(final_path_.data(), temp_path_.data(), images_len);
  std::snprintf(final_path_.data() + images_len, final_path_.size() - images_len, "%s", file_name_.data());
  const char* tmp = temp_path_.data();
  const char* fin = final_path_.data();

  // 1. The pixels into the temporary file, then fsync.
  const int fd = ::open(tmp, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return errno_error(errno, "cannot create the image file", tmp);
  std::uint32_t crc = crc32_update(0, header, header_len);
  int err = 0;
  bool ok = write_all(fd, header, header_len, err);
  if (ok && img.stride == img.width) {  // packed (the capture worker's slots): one write
    const std::size_t n = static_cast<std::size_t>(img.width) * img.height;
    crc = crc32_update(crc, img.data, n);
    ok = write_all(fd, img.data, n, err);
  } else {
    for (std::uint32_t row = 0; ok && row < img.height; ++row) {
      const std::uint8_t* p = img.data + static_cast<std::size_t>(row) * img.stride;
      crc = crc32_update(crc, p, img.width);
      ok = write_all(fd, p, img.width, err);
    }
  }
  if (ok) probe(StoreStep::temp_written);
  if (ok && ::fsync(fd) != 0) {
    ok = false;
    err = errno;
  }
  if (::close(fd) != 0 && ok) {
    ok = false;
    err = errno;
  }
  if (!ok) {
    ::unlink(tmp);
    return errno_error(err, "cannot write the image file", tmp);
  }
  probe(StoreStep::temp_synced);
  // 2. Into its name, and the folder's entry onto the disk.
  if (::rename(tmp, fin) != 0) {
    const int e = errno;
    ::unlink(tmp);
    return errno_error(e, "cannot rename the image file", fin);
  }
  probe(StoreStep::renamed);
  if (::fsync(images_fd_) != 0) {
    const int e = errno;
    ::unlink(fin);
    return errno_error(e, "cannot sync the images folder", fin);
  }
  probe(StoreStep::folder_synced);

  // 3. The row.
  sqlite3_stmt* st = insert_;
  sqlite3_reset(st);
  int c = 1;
  char file[48];
  std::snprintf(file, sizeof file, "images/%.32s", file_name_.data());
  sqlite3_bind_int64(st, c++, id);
  sqlite3_bind_text(st, c++, file, -1, SQLITE_STATIC);
  sqlite3_bind_int64(st, c++, crc);
  sqlite3_bind_int64(st, c++, static_cast<sqlite3_int64>(bytes));
  sqlite3_bind_int64(st, c++, img.width);
  sqlite3_bind_int64(st, c++, img.height);
  sqlite3_bind_int64(st, c++, r.t);
  sqlite3_bind_int64(st, c++, r.wall_ns);
  for (int i = 0; i < 3; ++i) sqlite3_bind_double(st, c++, r.position[i]);
  sqlite3_bind_double(st, c++, r.roll);
  sqlite3_bind_double(st, c++, r.pitch);
  sqlite3_bind_double(st, c++, r.yaw);
  for (const auto& ij : kCovIndex) sqlite3_bind_double(st, c++, r.covariance(ij[0], ij[1]));
  sqlite3_bind_int(st, c++, r.position_valid ? 1 : 0);
  const std::string_view sources = r.sources.view(), camera = r.camera.view(), mission = r.mission.view();
  sqlite3_bind_text(st, c++, sources.data(), static_cast<int>(sources.size()), SQLITE_STATIC);
  sqlite3_bind_text(st, c++, camera.data(), static_cast<int>(camera.size()), SQLITE_STATIC);
  sqlite3_bind_int64(st, c++, r.exposure_ns);
  sqlite3_bind_int(st, c++, r.gain);
  sqlite3_bind_int64(st, c++, r.sequence);
  sqlite3_bind_text(st, c++, mission.data(), static_cast<int>(mission.size()), SQLITE_STATIC);
  sqlite3_bind_int(st, c++, r.item);
  const int rc = sqlite3_step(st);
  sqlite3_reset(st);
  sqlite3_clear_bindings(st);
  if (rc != SQLITE_DONE) {
    const Error e = sql_error("cannot commit the capture's row");
    // No row: the file goes, so that nothing is left without one.
    ::unlink(fin);
    ::fsync(images_fd_);
    return e;
  }
  probe(StoreStep::committed);
  next_id_ = id + 1;
  return id;
}

Result<std::vector<CatalogEntry>> ImageCatalog::select(const char* where_and_order, std::string_view mission,
                                                       const double* box) const {
  char sql[1024];
  std::snprintf(sql, sizeof sql, "SELECT %s FROM captures %s", kColumns, where_and_order);
  Statement st;
  if (sqlite3_prepare_v2(db_, sql, -1, &st.st, nullptr) != SQLITE_OK) return sql_error("cannot query");
  if (!mission.empty()) sqlite3_bind_text(st.st, 1, mission.data(), static_cast<int>(mission.size()), SQLITE_TRANSIENT);
  if (box != nullptr) {
    for (int i = 0; i < 6; ++i) sqlite3_bind_double(st.st, i + 1, box[i]);
  }
  std::vector<CatalogEntry> out;
  int rc = 0;
  while ((rc = sqlite3_step(st.st)) == SQLITE_ROW) out.push_back(read_entry(st.st));
  if (rc != SQLITE_DONE) return sql_error("cannot query");
  return out;
}

Result<std::vector<CatalogEntry>> ImageCatalog::list(std::string_view mission) const {
  return select(mission.empty() ? "ORDER BY id" : "WHERE mission = ?1 ORDER BY id", mission, nullptr);
}

Result<std::vector<CatalogEntry>> ImageCatalog::near(const Eigen::Vector3d& p, double radius) const {
  if (!p.allFinite() || !std::isfinite(radius) || radius < 0.0) {
    return Error(Errc::invalid_argument, "near: the point must be finite and the radius finite and >= 0");
  }
  const double box[6] = {p.x() - radius, p.x() + radius, p.y() - radius, p.y() + radius, p.z() - radius, p.z() + radius};
  auto rows = select("WHERE x BETWEEN ?1 AND ?2 AND y BETWEEN ?3 AND ?4 AND z BETWEEN ?5 AND ?6 ORDER BY id", {}, box);
  if (!rows) return rows;
  std::vector<CatalogEntry> out;
  for (CatalogEntry& e : *rows) {
    e.distance = (e.record.position - p).norm();
    if (e.distance <= radius) out.push_back(std::move(e));
  }
  std::stable_sort(out.begin(), out.end(), [](const CatalogEntry& a, const CatalogEntry& b) { return a.distance < b.distance; });
  return out;
}

Result<std::vector<CatalogEntry>> ImageCatalog::covering(const Eigen::Vector2d& floor_point,
                                                         const DownCamera& camera) const {
  if (!floor_point.allFinite()) return Error(Errc::invalid_argument, "covers: the floor point must be finite");
  if (!hal::kit::is_valid(camera.model)) return Error(Errc::invalid_argument, "covers: the camera calibration is not usable");
  auto rows = list();
  if (!rows) return rows;
  std::vector<CatalogEntry> out;
  for (CatalogEntry& e : *rows) {
    if (sees_floor_point(camera, body_pose(e.record), floor_point)) out.push_back(std::move(e));
  }
  return out;
}

Result<std::vector<CatalogEntry>> ImageCatalog::covering(Surface surface, const Eigen::Vector2d& at,
                                                         const DownCamera& camera, const HoldBox& hold) const {
  if (!is_valid(hold)) return Error(Errc::invalid_argument, "covers: the hold's box is empty or not finite");
  if (!hal::kit::is_valid(camera.model)) return Error(Errc::invalid_argument, "covers: the camera calibration is not usable");
  if (!on_surface(hold, surface, at)) {
    const auto [lo, hi] = surface_extent(hold, surface);
    char why[256];
    std::snprintf(why, sizeof why, "covers: (%g, %g) is not on the %s%s: %s must be within [%g, %g] and %s within [%g, %g]",
                  at.x(), at.y(), surface_name(surface), is_wall(surface) ? " wall" : "", first_axis(surface), lo.x(),
                  hi.x(), second_axis(surface), lo.y(), hi.y());
    return Error(Errc::invalid_argument, why);
  }
  auto rows = list();
  if (!rows) return rows;
  std::vector<CatalogEntry> out;
  for (CatalogEntry& e : *rows) {
    if (sees_surface_point(camera, body_pose(e.record), hold, surface, at)) out.push_back(std::move(e));
  }
  return out;
}

EntryCheck ImageCatalog::check(const CatalogEntry& entry) const {
  EntryCheck c;
  c.id = entry.id;
  const std::string path = folder_ + "/" + entry.file;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    c.problem = entry.file + ": " + std::strerror(errno);
    return c;
  }
  std::string bytes;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      c.problem = entry.file + ": read: " + std::strerror(errno);
      ::close(fd);
      return c;
    }
    if (n == 0) break;
    bytes.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  if (bytes.size() != entry.bytes) {
    c.problem = entry.file + ": " + std::to_string(bytes.size()) + " bytes, the row says " + std::to_string(entry.bytes);
    return c;
  }
  if (crc32_update(0, bytes.data(), bytes.size()) != entry.crc32) {
    c.problem = entry.file + ": CRC-32 does not match the row";
    return c;
  }
  const auto pgm = parse_pgm(bytes);
  if (!pgm) {
    c.problem = entry.file + ": " + pgm.error().message();
    return c;
  }
  if (pgm->width != entry.width || pgm->height != entry.height) {
    c.problem = entry.file + ": image size differs from the row";
    return c;
  }
  c.ok = true;
  return c;
}

}  // namespace payload::catalog

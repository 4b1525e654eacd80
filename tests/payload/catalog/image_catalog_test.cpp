// The catalog's store, reopen and leftovers, checks and refusals.
#include <fcntl.h>
#include <sqlite3.h>
#include <sys/resource.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <csignal>
#include <fstream>

#include "payload/catalog/crc32.hpp"
#include "payload/catalog/image_catalog.hpp"
#include "payload/catalog/pgm.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"

using namespace payload::catalog;
using catalog_test::make_pixels;
using catalog_test::make_record;
using catalog_test::ScratchFolder;

namespace {

std::string read_file(const std::filesystem::path& p) {
  std::string bytes(std::filesystem::file_size(p), '\0');
  std::ifstream in(p, std::ios::binary);
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}

std::unique_ptr<ImageCatalog> open_write(const std::string& dir, const CatalogOptions& o = {}) {
  auto c = ImageCatalog::open(dir, OpenMode::write, o);
  REQUIRE(c.ok());
  return std::move(c).value();
}

std::int64_t store_one(ImageCatalog& c, int n, std::uint32_t w = 64, std::uint32_t h = 48) {
  const auto px = make_pixels(w, h, static_cast<std::uint32_t>(n));
  const auto id = c.store(make_record(n), GreyImageView{px.data(), w, h, w});
  REQUIRE(id.ok());
  return *id;
}

}  // namespace

TEST_CASE("crc32 matches the IEEE check value and is incremental", "[catalog]") {
  const char text[] = "123456789";
  CHECK(crc32_update(0, text, 9) == 0xCBF43926u);
  CHECK(crc32_update(crc32_update(0, text, 4), text + 4, 5) == 0xCBF43926u);
}

TEST_CASE("a stored capture reads back with every field, its file a PGM of its pixels with the recorded CRC",
          "[catalog]") {
  ScratchFolder dir;
  auto cat = open_write(dir.str());
  const std::uint32_t w = 40, h = 30, stride = 48;  // a strided view is stored packed
  std::vector<std::uint8_t> frame(static_cast<std::size_t>(stride) * h, 0xEE);
  const auto px = make_pixels(w, h, 7);
  for (std::uint32_t y = 0; y < h; ++y) std::copy_n(px.begin() + y * w, w, frame.begin() + y * stride);
  const CaptureRecord r = make_record(3);
  const auto id = cat->store(r, GreyImageView{frame.data(), w, h, stride});
  REQUIRE(id.ok());
  CHECK(*id == 1);

  const auto rows = cat->list();
  REQUIRE(rows.ok());
  REQUIRE(rows->size() == 1);
  const CatalogEntry& e = rows->front();
  CHECK(e.id == 1);
  CHECK(e.file == "images/0000000001.pgm");
  CHECK(e.width == w);
  CHECK(e.height == h);
  CHECK(e.record.t == r.t);
  CHECK(e.record.wall_ns == r.wall_ns);
  CHECK(e.record.position == r.position);
  CHECK(e.record.roll == r.roll);
  CHECK(e.record.pitch == r.pitch);
  CHECK(e.record.yaw == r.yaw);
  // The upper triangle is stored; the matrix comes back symmetric.
  for (int i = 0; i < 4; ++i) {
    for (int j = i; j < 4; ++j) {
      CHECK(e.record.covariance(i, j) == r.covariance(i, j));
      CHECK(e.record.covariance(j, i) == r.covariance(i, j));
    }
  }
  CHECK(e.record.position_valid == r.position_valid);
  CHECK(e.record.sources.view() == "laser,mirror_height,tracker");
  CHECK(e.record.camera.view() == "down");
  CHECK(e.record.exposure_ns == r.exposure_ns);
  CHECK(e.record.gain == r.gain);
  CHECK(e.record.sequence == r.sequence);
  CHECK(e.record.mission.view() == "hold_survey");
  CHECK(e.record.item == r.item);

  const std::string bytes = read_file(dir.path() / e.file);
  CHECK(bytes.size() == e.bytes);
  CHECK(crc32_update(0, bytes.data(), bytes.size()) == e.crc32);
  const auto pgm = parse_pgm(bytes);
  REQUIRE(pgm.ok());
  CHECK(pgm->width == w);
  CHECK(pgm->height == h);
  CHECK(pgm->pixels == px);
  CHECK(cat->check(e).ok);
}

TEST_CASE("the catalog database is in WAL mode", "[catalog]") {
  ScratchFolder dir;
  {
    auto cat = open_write(dir.str());
    store_one(*cat, 1);
  }
  sqlite3* db = nullptr;
  REQUIRE(sqlite3_open_v2((dir.str() + "/catalog.db").c_str(), &db, SQLITE_OPEN_READONLY, nullptr) == SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  REQUIRE(sqlite3_prepare_v2(db, "PRAGMA journal_mode", -1, &st, nullptr) == SQLITE_OK);
  REQUIRE(sqlite3_step(st) == SQLITE_ROW);
  CHECK(std::string(reinterpret_cast<const char*>(sqlite3_column_text(st, 0))) == "wal");
  sqlite3_finalize(st);
  sqlite3_close(db);
}

TEST_CASE("ids continue after a reopen", "[catalog]") {
  ScratchFolder dir;
  {
    auto cat = open_write(dir.str());
    CHECK(store_one(*cat, 1) == 1);
    CHECK(store_one(*cat, 2) == 2);
  }
  auto cat = open_write(dir.str());
  CHECK(cat->open_report().rows == 2);
  CHECK(store_one(*cat, 3) == 3);
  REQUIRE(cat->list()->size() == 3);
}

TEST_CASE("opening for writing removes temp files and images without a row and reports them, read-only only reports",
          "[catalog]") {
  ScratchFolder dir;
  {
    auto cat = open_write(dir.str());
    store_one(*cat, 1);
  }
  // What a store cut by a crash leaves: a temp file, and a renamed file whose row never committed.
  std::ofstream(dir.path() / "images/0000000002.pgm.tmp") << "P5\n2 2\n255\nab";
  std::ofstream(dir.path() / "images/0000000003.pgm") << "P5\n1 1\n255\nx";
  std::ofstream(dir.path() / "images/notes.txt") << "not ours";
  {
    auto ro = ImageCatalog::open(dir.str(), OpenMode::read_only);
    REQUIRE(ro.ok());
    const OpenReport& rep = (*ro)->open_report();
    CHECK(rep.rows == 1);
    CHECK(rep.temp_files == 1);
    CHECK(rep.orphan_images == 1);
    REQUIRE(rep.orphan_files.size() == 1);
    CHECK(rep.orphan_files[0] == "0000000003.pgm");
    CHECK_FALSE(rep.removed);
    CHECK(std::filesystem::exists(dir.path() / "images/0000000003.pgm"));
  }
  auto cat = open_write(dir.str());
  const OpenReport& rep = cat->open_report();
  CHECK(rep.temp_files == 1);
  CHECK(rep.orphan_images == 1);
  CHECK(rep.removed);
  CHECK_FALSE(std::filesystem::exists(dir.path() / "images/0000000003.pgm"));
  CHECK_FALSE(std::filesystem::exists(dir.path() / "images/0000000002.pgm.tmp"));
  CHECK(std::filesystem::exists(dir.path() / "images/notes.txt"));  // not ours: left alone
  CHECK(std::filesystem::exists(dir.path() / "images/0000000001.pgm"));
  CHECK(store_one(*cat, 2) == 2);  // the orphan's id is free again
}

TEST_CASE("a row whose image was deleted is reported at open and fails its check", "[catalog]") {
  ScratchFolder dir;
  {
    auto cat = open_write(dir.str());
    store_one(*cat, 1);
    store_one(*cat, 2);
  }
  std::filesystem::remove(dir.path() / "images/0000000001.pgm");
  auto cat = open_write(dir.str());
  CHECK(cat->open_report().rows_without_image == 1);
  REQUIRE(cat->open_report().ids_without_image == std::vector<std::int64_t>{1});
  const auto rows = cat->list();
  REQUIRE(rows->size() == 2);
  CHECK_FALSE(cat->check((*rows)[0]).ok);
  CHECK(cat->check((*rows)[1]).ok);
  CHECK(store_one(*cat, 3) == 3);  // ids are not reused
}

TEST_CASE("a changed byte in an image fails its check", "[catalog]") {
  ScratchFolder dir;
  auto cat = open_write(dir.str());
  store_one(*cat, 1);
  const auto rows = cat->list();
  const auto path = dir.path() / (*rows)[0].file;
  std::string bytes = read_file(path);
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x01);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
  const EntryCheck c = cat->check((*rows)[0]);
  CHECK_FALSE(c.ok);
  CHECK(c.problem.find("CRC-32") != std::string::npos);
}

TEST_CASE("a second writer is refused while the first holds the catalog", "[catalog]") {
  ScratchFolder dir;
  auto first = open_write(dir.str());
  const auto second = ImageCatalog::open(dir.str(), OpenMode::write);
  REQUIRE_FALSE(second.ok());
  CHECK(second.error().code() == hal::kit::Errc::failed_precondition);
  CHECK(second.error().view().find("another process is writing") != std::string_view::npos);
  // A reader is not refused.
  CHECK(ImageCatalog::open(dir.str(), OpenMode::read_only).ok());
}

TEST_CASE("read-only: a folder without a catalog is not found, and store is refused", "[catalog]") {
  ScratchFolder dir;
  const auto missing = ImageCatalog::open(dir.str(), OpenMode::read_only);
  REQUIRE_FALSE(missing.ok());
  CHECK(missing.error().code() == hal::kit::Errc::not_found);
  { auto cat = open_write(dir.str()); }
  auto ro = ImageCatalog::open(dir.str(), OpenMode::read_only);
  REQUIRE(ro.ok());
  const auto px = make_pixels(8, 8, 1);
  const auto id = (*ro)->store(make_record(1), GreyImageView{px.data(), 8, 8, 8});
  REQUIRE_FALSE(id.ok());
  CHECK(id.error().code() == hal::kit::Errc::failed_precondition);
}

TEST_CASE("bad captures are refused: no pixels, a stride shorter than a row, a pose that is not finite", "[catalog]") {
  ScratchFolder dir;
  auto cat = open_write(dir.str());
  const auto px = make_pixels(8, 8, 1);
  CHECK(cat->store(make_record(1), GreyImageView{nullptr, 8, 8, 8}).error().code() == hal::kit::Errc::invalid_argument);
  CHECK(cat->store(make_record(1), GreyImageView{px.data(), 8, 8, 4}).error().code() == hal::kit::Errc::invalid_argument);
  CaptureRecord r = make_record(1);
  r.position.x() = std::numeric_limits<double>::quiet_NaN();
  CHECK(cat->store(r, GreyImageView{px.data(), 8, 8, 8}).error().code() == hal::kit::Errc::invalid_argument);
  CHECK(cat->list()->empty());
}

TEST_CASE("a capture that would eat into the reserved free space is refused as no space, and leaves nothing",
          "[catalog]") {
  ScratchFolder dir;
  CatalogOptions o;
  o.reserve_bytes = std::uint64_t{1} << 62;  // more than any disk
  auto cat = open_write(dir.str(), o);
  const auto px = make_pixels(16, 16, 1);
  const auto id = cat->store(make_record(1), GreyImageView{px.data(), 16, 16, 16});
  REQUIRE_FALSE(id.ok());
  CHECK(id.error().code() == hal::kit::Errc::unavailable);
  CHECK(id.error().view().find("no space") != std::string_view::npos);
  CHECK(cat->list()->empty());
  CHECK(std::filesystem::is_empty(dir.path() / "images"));
}

TEST_CASE("a write the file-size limit cuts (EFBIG) is refused as no space, leaves no file, and the next capture is stored",
          "[catalog]") {
  ScratchFolder dir;
  { auto cat = open_write(dir.str()); }  // the database exists before the limit
  // The child: files may not grow past 64 KiB; SIGXFSZ ignored, so write() fails with EFBIG.
  const int status = catalog_test::in_child([&] {
    CatalogOptions o;
    o.reserve_bytes = 0;
    auto cat = ImageCatalog::open(dir.str(), OpenMode::write, o);
    if (!cat) return 10;
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{64 * 1024, 64 * 1024};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) return 11;
    const auto big = make_pixels(320, 240, 1);
    const auto refused = (*cat)->store(make_record(1), GreyImageView{big.data(), 320, 240, 320});
    if (refused.ok()) return 12;
    if (refused.error().code() != hal::kit::Errc::unavailable) return 13;
    if (refused.error().view().find("EFBIG") == std::string_view::npos) return 14;
    const auto small = make_pixels(32, 24, 2);
    const auto stored = (*cat)->store(make_record(2), GreyImageView{small.data(), 32, 24, 32});
    if (!stored.ok()) return 15;
    return 0;
  });
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);
  auto cat = open_write(dir.str());
  CHECK(cat->open_report().temp_files == 0);
  CHECK(cat->open_report().orphan_images == 0);
  const auto rows = cat->list();
  REQUIRE(rows->size() == 1);
  CHECK((*rows)[0].width == 32);
  CHECK(cat->check((*rows)[0]).ok);
}

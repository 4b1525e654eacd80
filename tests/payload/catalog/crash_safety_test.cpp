// The catalog survives its writer being killed (SIGKILL) anywhere: every
// committed row has its whole image (size and CRC-32 match, the PGM parses
// to the row's size) and no row lacks its image; what a cut store leaves is
// removed when the catalog is opened again.
//
// Two proofs: a writer child killed at random times over many rounds
// (seeded), and a child stopped exactly after each step of a store (the
// store's probe), so that every window of the write order is hit.
// SIGKILL keeps the page cache: these prove the order of the steps, not that
// the fsyncs reach the platter (a power cut; scripts/image --powercut is the
// place for that).
#include <signal.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <random>

#include "payload/catalog/image_catalog.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"

using namespace payload::catalog;
using catalog_test::make_pixels;
using catalog_test::make_record;
using catalog_test::ScratchFolder;

namespace {

CatalogOptions no_reserve() {
  CatalogOptions o;
  o.reserve_bytes = 0;
  return o;
}

// Stores captures of varying sizes until killed.
[[noreturn]] void writer(const std::string& dir, std::uint32_t seed) {
  auto cat = ImageCatalog::open(dir, OpenMode::write, no_reserve());
  if (!cat) ::_exit(10);
  std::mt19937 rng(seed);
  for (int n = 0;; ++n) {
    const std::uint32_t w = 64 + rng() % 400, h = 48 + rng() % 300;
    const auto px = make_pixels(w, h, rng());
    if (!(*cat)->store(make_record(n), GreyImageView{px.data(), w, h, w})) ::_exit(11);
  }
}

struct Audit {
  std::size_t rows = 0;
  std::uint32_t leftovers = 0;
};

// Reopens for writing (removing what a cut store left) and checks every row.
Audit audit(const std::string& dir) {
  auto cat = ImageCatalog::open(dir, OpenMode::write, no_reserve());
  REQUIRE(cat.ok());
  const OpenReport& rep = (*cat)->open_report();
  CHECK(rep.rows_without_image == 0);
  const auto rows = (*cat)->list();
  REQUIRE(rows.ok());
  for (const CatalogEntry& e : *rows) {
    const EntryCheck c = (*cat)->check(e);
    INFO("row " << e.id << ": " << c.problem);
    CHECK(c.ok);
  }
  // Ids are dense: an orphan's id is given out again, a committed one never.
  if (!rows->empty()) CHECK(rows->back().id == static_cast<std::int64_t>(rows->size()));
  // A second open finds nothing left over.
  Audit a{rows->size(), rep.temp_files + rep.orphan_images};
  cat.value().reset();
  auto again = ImageCatalog::open(dir, OpenMode::read_only);
  REQUIRE(again.ok());
  CHECK((*again)->open_report().temp_files == 0);
  CHECK((*again)->open_report().orphan_images == 0);
  return a;
}

void sleep_us(long us) {
  timespec ts{us / 1000000, (us % 1000000) * 1000};
  ::nanosleep(&ts, nullptr);
}

struct StopAt {
  StoreStep step;
};

void kill_at(StoreStep step, void* context) {
  if (step == static_cast<StopAt*>(context)->step) ::raise(SIGKILL);
}

}  // namespace

TEST_CASE("a writer killed at random points leaves every committed row with its whole image", "[catalog][crash]") {
  ScratchFolder dir;
  std::mt19937 rng(20261218);
  std::size_t rows_before = 0;
  std::uint32_t leftovers = 0;
  const int rounds = 12;
  for (int round = 0; round < rounds; ++round) {
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) writer(dir.str(), rng());
    // Long enough for the first rounds to open the catalog and store a few.
    sleep_us(20000 + static_cast<long>(rng() % 180000));
    REQUIRE(::kill(pid, SIGKILL) == 0);
    int status = 0;
    REQUIRE(::waitpid(pid, &status, 0) == pid);
    // Killed, not failed on its own.
    REQUIRE(WIFSIGNALED(status));
    REQUIRE(WTERMSIG(status) == SIGKILL);
    const Audit a = audit(dir.str());
    CHECK(a.rows >= rows_before);  // nothing committed is lost
    rows_before = a.rows;
    leftovers += a.leftovers;
  }
  INFO("rows " << rows_before << ", cut stores cleaned up " << leftovers);
  CHECK(rows_before > 0);
  WARN("crash rounds: " << rounds << ", rows committed " << rows_before << ", cut stores cleaned up " << leftovers);
}

TEST_CASE("a writer killed after each step of a store leaves the catalog consistent, the capture in it only once committed",
          "[catalog][crash]") {
  const StoreStep steps[] = {StoreStep::temp_written, StoreStep::temp_synced, StoreStep::renamed,
                             StoreStep::folder_synced, StoreStep::committed};
  for (const StoreStep step : steps) {
    DYNAMIC_SECTION("killed after step " << static_cast<int>(step)) {
      ScratchFolder dir;
      const pid_t pid = ::fork();
      REQUIRE(pid >= 0);
      if (pid == 0) {
        StopAt stop{step};
        CatalogOptions o = no_reserve();
        o.probe = kill_at;
        o.probe_context = &stop;
        auto cat = ImageCatalog::open(dir.str(), OpenMode::write, o);
        if (!cat) ::_exit(10);
        const auto px = make_pixels(100, 80, 1);
        // The first store is interrupted where the step says; then nothing else runs.
        (void)(*cat)->store(make_record(1), GreyImageView{px.data(), 100, 80, 100});
        ::_exit(12);
      }
      int status = 0;
      REQUIRE(::waitpid(pid, &status, 0) == pid);
      REQUIRE(WIFSIGNALED(status));
      auto cat = ImageCatalog::open(dir.str(), OpenMode::write, no_reserve());
      REQUIRE(cat.ok());
      const OpenReport& rep = (*cat)->open_report();
      CHECK(rep.rows_without_image == 0);
      const auto rows = (*cat)->list();
      if (step == StoreStep::committed) {
        REQUIRE(rows->size() == 1);
        CHECK((*cat)->check(rows->front()).ok);
        CHECK(rep.temp_files + rep.orphan_images == 0);
      } else {
        CHECK(rows->empty());
        const bool before_rename = step == StoreStep::temp_written || step == StoreStep::temp_synced;
        CHECK(rep.temp_files == (before_rename ? 1u : 0u));
        CHECK(rep.orphan_images == (before_rename ? 0u : 1u));
        CHECK(std::filesystem::is_empty(dir.path() / "images"));
      }
    }
  }
}

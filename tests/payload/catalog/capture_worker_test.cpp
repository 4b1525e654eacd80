// The capture worker: what is enqueued is stored on its thread, a full queue
// drops and counts, a full disk is refused and counted and the worker goes on.
#include <sys/resource.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <csignal>
#include <thread>

#include "payload/catalog/capture_worker.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"

using namespace payload::catalog;
using catalog_test::make_pixels;
using catalog_test::make_record;
using catalog_test::ScratchFolder;

namespace {

std::unique_ptr<ImageCatalog> open_write(const std::string& dir, std::uint64_t reserve = 16u << 20) {
  CatalogOptions o;
  o.reserve_bytes = reserve;
  auto c = ImageCatalog::open(dir, OpenMode::write, o);
  REQUIRE(c.ok());
  return std::move(c).value();
}

bool wait_until_idle(const CaptureWorker& w) {
  for (int i = 0; i < 3000 && w.pending() > 0; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  return w.pending() == 0;
}

}  // namespace

TEST_CASE("captures enqueued while the worker runs are all stored, with their records", "[catalog][worker]") {
  ScratchFolder dir;
  auto cat = open_write(dir.str());
  CaptureWorkerConfig cfg;
  cfg.capacity = 4;
  cfg.max_width = 64;
  cfg.max_height = 48;
  CaptureWorker worker(*cat, cfg);
  worker.start();
  int accepted = 0;
  for (int n = 1; n <= 10; ++n) {
    const auto px = make_pixels(64, 48, static_cast<std::uint32_t>(n));
    // The loop does not wait; here the test waits for a free slot so that none is dropped.
    bool ok = false;
    for (int tries = 0; tries < 2000 && !ok; ++tries) {
      ok = worker.try_enqueue(make_record(n), GreyImageView{px.data(), 64, 48, 64});
      if (!ok) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    accepted += ok ? 1 : 0;
  }
  REQUIRE(wait_until_idle(worker));
  worker.stop();
  const CaptureCounters c = worker.counters();
  CHECK(c.enqueued == 10);
  CHECK(c.stored == 10);
  CHECK(c.refused_no_space == 0);
  CHECK(c.failed == 0);
  const auto rows = cat->list();
  REQUIRE(rows->size() == 10);
  for (int n = 1; n <= 10; ++n) {
    const CatalogEntry& e = (*rows)[static_cast<std::size_t>(n - 1)];
    CHECK(e.record.t == make_record(n).t);
    CHECK(cat->check(e).ok);
  }
  CHECK(accepted == 10);
}

TEST_CASE("a full queue drops the newest captures and counts them, stop() stores what was queued",
          "[catalog][worker]") {
  ScratchFolder dir;
  auto cat = open_write(dir.str());
  CaptureWorkerConfig cfg;
  cfg.capacity = 3;
  cfg.max_width = 32;
  cfg.max_height = 32;
  CaptureWorker worker(*cat, cfg);  // not started: nothing drains the queue yet
  const auto px = make_pixels(32, 32, 1);
  int accepted = 0;
  for (int n = 1; n <= 7; ++n) accepted += worker.try_enqueue(make_record(n), GreyImageView{px.data(), 32, 32, 32}) ? 1 : 0;
  CHECK(accepted == 3);
  CHECK(worker.counters().dropped_queue_full == 4);
  CHECK(worker.pending() == 3);
  worker.start();
  worker.stop();
  CHECK(worker.counters().stored == 3);
  const auto rows = cat->list();
  REQUIRE(rows->size() == 3);
  CHECK((*rows)[0].record.t == make_record(1).t);  // the oldest were kept
  CHECK((*rows)[2].record.t == make_record(3).t);
  CHECK(worker.status_line().find("4 dropped (queue full)") != std::string::npos);
}

TEST_CASE("frames without pixels or larger than a slot are dropped and counted", "[catalog][worker]") {
  ScratchFolder dir;
  auto cat = open_write(dir.str());
  CaptureWorkerConfig cfg;
  cfg.capacity = 2;
  cfg.max_width = 32;
  cfg.max_height = 24;
  CaptureWorker worker(*cat, cfg);
  const auto px = make_pixels(33, 24, 1);
  CHECK_FALSE(worker.try_enqueue(make_record(1), GreyImageView{px.data(), 33, 24, 33}));
  CHECK_FALSE(worker.try_enqueue(make_record(1), GreyImageView{px.data(), 32, 25, 32}));
  CHECK_FALSE(worker.try_enqueue(make_record(1), GreyImageView{nullptr, 32, 24, 32}));
  CHECK(worker.counters().dropped_bad_frame == 3);
  CHECK(worker.counters().dropped_queue_full == 0);
  CHECK(worker.try_enqueue(make_record(1), GreyImageView{px.data(), 32, 24, 33}));  // a strided view fits
  worker.start();
  worker.stop();
  CHECK(worker.counters().stored == 1);
}

TEST_CASE("a capture refused for no space is counted with its error, and the worker stores the next one",
          "[catalog][worker]") {
  ScratchFolder dir;
  { auto cat = open_write(dir.str()); }
  int pipe_fd[2];
  REQUIRE(::pipe(pipe_fd) == 0);
  // In a child: files may not grow past 64 KiB (write() fails with EFBIG once SIGXFSZ is ignored).
  const int status = catalog_test::in_child([&] {
    ::close(pipe_fd[0]);
    auto cat = ImageCatalog::open(dir.str(), OpenMode::write, CatalogOptions{0, nullptr, nullptr});
    if (!cat) return 10;
    CaptureWorkerConfig cfg;
    cfg.capacity = 4;
    cfg.max_width = 320;
    cfg.max_height = 240;
    CaptureWorker worker(**cat, cfg);
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit lim{64 * 1024, 64 * 1024};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) return 11;
    worker.start();
    const auto big = make_pixels(320, 240, 1);    // 76.8 kB: over the limit
    const auto small = make_pixels(64, 48, 2);
    if (!worker.try_enqueue(make_record(1), GreyImageView{big.data(), 320, 240, 320})) return 12;
    if (!worker.try_enqueue(make_record(2), GreyImageView{small.data(), 64, 48, 64})) return 13;
    if (!wait_until_idle(worker)) return 14;
    const std::string line = worker.status_line();
    const CaptureCounters c = worker.counters();
    worker.stop();
    const std::uint64_t out[3] = {c.stored, c.refused_no_space, c.failed};
    if (::write(pipe_fd[1], out, sizeof out) != static_cast<ssize_t>(sizeof out)) return 15;
    if (::write(pipe_fd[1], line.data(), line.size()) != static_cast<ssize_t>(line.size())) return 16;
    return 0;
  });
  ::close(pipe_fd[1]);
  std::uint64_t got[3] = {};
  REQUIRE(::read(pipe_fd[0], got, sizeof got) == static_cast<ssize_t>(sizeof got));
  char line[1024] = {};
  const ssize_t n = ::read(pipe_fd[0], line, sizeof line - 1);
  ::close(pipe_fd[0]);
  REQUIRE(WIFEXITED(status));
  REQUIRE(WEXITSTATUS(status) == 0);
  CHECK(got[0] == 1);  // stored: the small one, after the refusal
  CHECK(got[1] == 1);  // refused for no space
  CHECK(got[2] == 0);
  REQUIRE(n > 0);
  const std::string status_text(line, static_cast<std::size_t>(n));
  INFO(status_text);
  CHECK(status_text.find("1 refused (no space)") != std::string::npos);
  CHECK(status_text.find("EFBIG") != std::string::npos);
  auto cat = open_write(dir.str());
  CHECK(cat->open_report().temp_files == 0);
  CHECK(cat->open_report().orphan_images == 0);
  REQUIRE(cat->list()->size() == 1);
  CHECK((*cat->list())[0].width == 64);
}

TEST_CASE("each stored capture is confirmed once, in order, with its catalog id and record", "[catalog][worker]") {
  ScratchFolder dir;
  auto cat = open_write(dir.str());
  CaptureWorkerConfig cfg;
  cfg.capacity = 2;
  cfg.max_width = 32;
  cfg.max_height = 24;
  CaptureWorker worker(*cat, cfg);
  worker.start();
  const int n = static_cast<int>(CaptureWorker::kConfirmations) + 8;  // after the first 4, more than the ring keeps
  for (int k = 1; k <= n; ++k) {
    const auto px = make_pixels(32, 24, static_cast<std::uint32_t>(k));
    bool ok = false;
    for (int tries = 0; tries < 2000 && !ok; ++tries) {
      ok = worker.try_enqueue(make_record(k), GreyImageView{px.data(), 32, 24, 32});
      if (!ok) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    REQUIRE(ok);
    if (k == 4) {  // a reader that takes the first ones as they come
      REQUIRE(wait_until_idle(worker));
      StoredCapture s;
      for (std::int64_t id = 1; id <= 4; ++id) {
        REQUIRE(worker.pop_stored(s));
        CHECK(s.id == id);
        CHECK(s.record.t == make_record(static_cast<int>(id)).t);
      }
      CHECK_FALSE(worker.pop_stored(s));
    }
  }
  REQUIRE(wait_until_idle(worker));
  worker.stop();
  // Captures 5..n were stored; the ring kept as many as it holds, the rest counted.
  std::vector<std::int64_t> ids;
  StoredCapture s;
  while (worker.pop_stored(s)) ids.push_back(s.id);
  REQUIRE(!ids.empty());
  CHECK(ids.front() == 5);
  for (std::size_t i = 1; i < ids.size(); ++i) CHECK(ids[i] == ids[i - 1] + 1);
  const CaptureCounters c = worker.counters();
  CHECK(c.stored == static_cast<std::uint64_t>(n));
  CHECK(c.not_reported == static_cast<std::uint64_t>(n - 4) - ids.size());
  CHECK(c.not_reported > 0);
}

// The loops' side of the capture worker, try_enqueue(), touches no heap:
// neither when a slot takes the capture nor when the queue is full.
#include <catch2/catch.hpp>

#include "payload/catalog/capture_worker.hpp"
#include "tests/payload/catalog/catalog_test_support.hpp"
#include "tests/support/allocation_counter.hpp"

using namespace payload::catalog;

TEST_CASE("try_enqueue allocates nothing, accepted or dropped", "[catalog][worker][alloc]") {
  catalog_test::ScratchFolder dir;
  auto cat = ImageCatalog::open(dir.str(), OpenMode::write);
  REQUIRE(cat.ok());
  CaptureWorkerConfig cfg;
  cfg.capacity = 4;
  CaptureWorker worker(**cat, cfg);  // not started: the worker's own allocations are not the loop's
  const auto px = catalog_test::make_pixels(752, 480, 1);
  const CaptureRecord r = catalog_test::make_record(1);
  const GreyImageView img{px.data(), 752, 480, 752};
  int accepted = 0;
  test_support::AllocationCounter allocations;
  for (int i = 0; i < 10; ++i) accepted += worker.try_enqueue(r, img) ? 1 : 0;
  const std::size_t seen = allocations.count();
  CHECK(seen == 0);
  CHECK(accepted == 4);
  CHECK(worker.counters().dropped_queue_full == 6);
}

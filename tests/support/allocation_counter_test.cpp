// Linked into every program that uses the allocation counter: proves that in
// this very program each form of operator new is counted, so an allocation
// test there cannot pass because nothing was counting.
#include <catch2/catch.hpp>
#include <cstdint>
#include <memory>
#include <new>
#include <vector>

#include "tests/support/allocation_counter.hpp"

namespace {
struct alignas(64) Overaligned {
  char bytes[64];
};
bool aligned64(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % 64 == 0; }
}  // namespace

TEST_CASE("the allocation counter of this program sees every form of operator new") {
  using test_support::AllocationCounter;
  // Counts are read into locals first: Catch's own bookkeeping may allocate.
  AllocationCounter all;
  AllocationCounter c;
  int* volatile one = new int(3);  // volatile: the pair may not be elided
  delete one;
  const std::size_t plain = c.count(), plain_bytes = c.bytes();
  c.restart();
  int* volatile five = new int[5];
  delete[] five;
  const std::size_t array = c.count();
  c.restart();
  int* volatile a = new (std::nothrow) int(4);
  delete a;
  char* volatile b = new (std::nothrow) char[7];
  delete[] b;
  const std::size_t nothrow = c.count();
  c.restart();
  Overaligned* volatile p = new Overaligned;
  const bool p_aligned = aligned64(p);
  delete p;
  Overaligned* volatile q = new Overaligned[3];
  const bool q_aligned = aligned64(q);
  delete[] q;
  Overaligned* volatile r = new (std::nothrow) Overaligned;
  delete r;
  Overaligned* volatile s = new (std::nothrow) Overaligned[2];
  delete[] s;
  const std::size_t aligned = c.count();
  c.restart();
  std::vector<int> v(100);  // through std::allocator
  auto u = std::make_unique<double>(1.0);
  const std::size_t library = c.count();
  const std::size_t total = all.count();
  const AllocationCounter idle;
  const std::size_t none = idle.count();

  CHECK(plain == 1);
  CHECK(plain_bytes == sizeof(int));
  CHECK(array == 1);
  CHECK(nothrow == 2);
  CHECK(aligned == 4);
  CHECK(p_aligned);
  CHECK(q_aligned);
  CHECK(library == 2);
  CHECK(v.size() + static_cast<std::size_t>(*u) == 101u);
  CHECK(total == 10);  // counters nest: the outer one saw them all
  CHECK(none == 0);
}

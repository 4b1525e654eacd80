#include "drivers/mavlink/mavlink_messages.hpp"

namespace drivers::mavlink {

namespace {
constexpr bool sorted_by_id() {
  for (std::size_t i = 1; i < kMessageTable.size(); ++i) {
    if (kMessageTable[i - 1].id >= kMessageTable[i].id) return false;
  }
  return true;
}
static_assert(sorted_by_id(), "find_message() searches kMessageTable by bisection");
}  // namespace

std::span<const MessageInfo> known_messages() noexcept { return kMessageTable; }

}  // namespace drivers::mavlink

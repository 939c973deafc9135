#pragma once
// Hot-path errors of the shm transport are small enum values (no strings, no allocation);
// off the hot path (create/attach) errors are dartcatch::Error with a message.
#include <cstdint>
#include <expected>
#include <string_view>

namespace dartcatch::shm {

enum class ShmError : std::uint8_t {
  pool_exhausted,    // loan(): every slot is in use; the frame is dropped and counted
  ring_empty,        // take(): nothing published yet
  segment_retired,   // the producer re-created the segment; re-attach by name
  not_attached,      // the handle is empty (moved from, or the reader was reclaimed)
  double_release,    // a reader released a slot it does not hold
  not_detached,      // reattach(): the slot is not a detached loan of this producer
};

template <class T>
using ShmResult = std::expected<T, ShmError>;

constexpr std::string_view to_string(ShmError e) noexcept {
  switch (e) {
    case ShmError::pool_exhausted: return "pool exhausted";
    case ShmError::ring_empty: return "ring empty";
    case ShmError::segment_retired: return "segment retired";
    case ShmError::not_attached: return "not attached";
    case ShmError::double_release: return "double release";
    case ShmError::not_detached: return "not a detached loan";
  }
  return "unknown";
}

}  // namespace dartcatch::shm

#pragma once
// Typed view of a frame-transport segment shared by Publisher and Subscriber: where the slot
// control words, reader table, rings and payloads are, and the two lock-free structures every
// side needs (the slot free list and the per-slot holder bits). Internal; the API is in
// publisher.hpp / subscriber.hpp.
#include <atomic>
#include <cstdint>

#include "dartcatch/shm/can_tx_ring.hpp"
#include "dartcatch/shm/frame_header.hpp"
#include "dartcatch/shm/latest_state.hpp"
#include "dartcatch/shm/region.hpp"
#include "dartcatch/shm/seqlock.hpp"
#include "dartcatch/shm/spsc_ring.hpp"
#include "dartcatch/shm/telemetry_ring.hpp"

namespace dartcatch::shm::detail {

inline constexpr std::uint32_t producer_bit = 1u << 31;
inline constexpr std::uint32_t no_slot = 0xFFFFFFFFu;

// holders: bit r = reader r holds (or has queued) a reference; bit 31 = the producer's loan.
// The slot is free exactly when the bits go to zero; whoever clears the last bit returns it.
struct alignas(64) SlotControl {
  std::atomic<std::uint32_t> holders{0};
  std::atomic<std::uint32_t> next_free{no_slot};
};

enum class ReaderState : std::uint32_t { free = 0, active = 1, leaving = 2 };

struct alignas(64) ReaderEntry {
  std::atomic<ReaderState> state{ReaderState::free};
  std::atomic<std::int32_t> pid{0};
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> ring_full_drops{0};
};

using SlotRing = SpscRing<std::uint32_t>;
using LatestBlock = SeqlockBlock<LatestState>;

class ChannelView {
 public:
  explicit ChannelView(Region region) noexcept;

  Region region;
  SegmentHeader* header;
  ReaderEntry* readers;
  SlotControl* slots;
  FrameHeader* frames;
  std::byte* payloads;
  std::uint64_t payload_stride;
  std::uint32_t slot_count;
  std::uint32_t max_frame_bytes;
  std::uint32_t max_readers;

  SlotRing& ring(std::uint32_t reader) const noexcept {
    return *region.at<SlotRing>(region.layout().reader_rings + reader * region.layout().reader_ring_stride);
  }
  std::byte* payload(std::uint32_t slot) const noexcept { return payloads + slot * payload_stride; }
  LatestBlock& latest() const noexcept { return *region.at<LatestBlock>(region.layout().latest_state); }
  TelemetryRing& telemetry() const noexcept { return *region.at<TelemetryRing>(region.layout().telemetry); }
  CanTxRing& can_tx() const noexcept { return *region.at<CanTxRing>(region.layout().can_tx); }

  // Treiber stack of free slot indices; the head carries a tag against ABA. Lock-free, any process.
  bool pop_free(std::uint32_t& slot) noexcept {
    std::uint64_t head = header->free_list_head.load(std::memory_order_acquire);
    for (;;) {
      const auto index = static_cast<std::uint32_t>(head);
      if (index == no_slot) return false;
      const std::uint32_t next = slots[index].next_free.load(std::memory_order_relaxed);
      const std::uint64_t desired = (((head >> 32) + 1) << 32) | next;
      if (header->free_list_head.compare_exchange_weak(head, desired, std::memory_order_acq_rel,
                                                        std::memory_order_acquire)) {
        slot = index;
        return true;
      }
    }
  }
  void push_free(std::uint32_t slot) noexcept {
    std::uint64_t head = header->free_list_head.load(std::memory_order_relaxed);
    for (;;) {
      slots[slot].next_free.store(static_cast<std::uint32_t>(head), std::memory_order_relaxed);
      const std::uint64_t desired = (((head >> 32) + 1) << 32) | slot;
      if (header->free_list_head.compare_exchange_weak(head, desired, std::memory_order_release,
                                                        std::memory_order_relaxed))
        return;
    }
  }

  // Drops one holder bit. Returns false when the bit was not set (a double release).
  bool drop_holder(std::uint32_t slot, std::uint32_t bit) noexcept {
    const std::uint32_t before = slots[slot].holders.fetch_and(~bit, std::memory_order_acq_rel);
    if ((before & bit) == 0) return false;
    if (before == bit) push_free(slot);  // the last holder returns the slot, exactly once
    return true;
  }

  // Slots currently on the free list (walks it; for tests and diagnostics, not concurrent use).
  std::uint32_t count_free() const noexcept;
};

}  // namespace dartcatch::shm::detail

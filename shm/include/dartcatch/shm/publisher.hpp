#pragma once
// Producer side of a frame channel, iceoryx style: loan() a slot, write the frame in place,
// publish() it to every attached reader. Overflow policy: the producer never blocks. No free
// slot -> loan() fails with pool_exhausted and the drop is counted in the segment; a reader
// whose ring is full misses that frame, counted for that reader and in the segment.
#include <bit>
#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/shm/channel_view.hpp"
#include "dartcatch/shm/shm_error.hpp"

namespace dartcatch::shm {

class Publisher;

// A slot loaned to the producer. Dropped unpublished, it goes back to the pool (RAII).
class Loan {
 public:
  Loan(Loan&& other) noexcept : view_(other.view_), slot_(other.slot_) { other.view_ = nullptr; }
  Loan& operator=(Loan&& other) noexcept {
    if (this != &other) {
      give_back();
      view_ = other.view_;
      slot_ = other.slot_;
      other.view_ = nullptr;
    }
    return *this;
  }
  Loan(const Loan&) = delete;
  Loan& operator=(const Loan&) = delete;
  ~Loan() { give_back(); }

  FrameHeader& header() const noexcept { return view_->frames[slot_]; }
  std::span<std::byte> payload() const noexcept { return {view_->payload(slot_), view_->max_frame_bytes}; }
  // The payload as a T, constructed in place (T must be plain bytes, and fit).
  template <class T>
  T* payload_as() const noexcept {
    static_assert(is_shm_payload_v<T>, "payloads are shared between processes: plain data only");
    if (sizeof(T) > view_->max_frame_bytes) return nullptr;
    return ::new (view_->payload(slot_)) T();
  }
  std::uint32_t slot() const noexcept { return slot_; }
  // Ends this handle without returning the slot: it stays loaned to the producer, known by its
  // index only, until Publisher::reattach(index) makes it a Loan again. For slots handed to a
  // device (a camera's buffer queue) and given back on another thread, so no Loan object has
  // to travel between threads.
  std::uint32_t detach() && noexcept {
    view_ = nullptr;
    return slot_;
  }

 private:
  friend class Publisher;
  Loan(detail::ChannelView* view, std::uint32_t slot) noexcept : view_(view), slot_(slot) {}
  void give_back() noexcept {
    if (view_ != nullptr) view_->drop_holder(slot_, detail::producer_bit);
    view_ = nullptr;
  }
  detail::ChannelView* view_;
  std::uint32_t slot_;
};

class Publisher {
 public:
  static Result<Publisher> create(const std::string& name, const SegmentConfig& config,
                                  const RegionOptions& options = {});
  Publisher(Publisher&&) noexcept = default;
  Publisher& operator=(Publisher&&) noexcept = default;
  ~Publisher();  // marks the segment retired so readers re-attach to a successor

  // Hot path: no allocation, no lock, no syscall.
  ShmResult<Loan> loan() noexcept {
    std::uint32_t slot = 0;
    if (!view_->pop_free(slot)) {
      view_->header->counters.pool_exhausted_drops.fetch_add(1, std::memory_order_relaxed);
      return std::unexpected(ShmError::pool_exhausted);
    }
    view_->slots[slot].holders.store(detail::producer_bit, std::memory_order_relaxed);
    return Loan(view_.get(), slot);
  }

  // A detached loan's slot as a Loan again (any thread of the producer's process). Fails with
  // not_detached when the slot is not loaned and unpublished — nothing is changed then. The
  // caller must reattach each detached slot once.
  ShmResult<Loan> reattach(std::uint32_t slot) noexcept {
    if (slot >= view_->slot_count ||
        view_->slots[slot].holders.load(std::memory_order_acquire) != detail::producer_bit) {
      return std::unexpected(ShmError::not_detached);
    }
    return Loan(view_.get(), slot);
  }

  // Hands the slot to every attached reader; returns how many got it. Never blocks.
  std::uint32_t publish(Loan&& loan) noexcept {
    const std::uint32_t slot = loan.slot_;
    loan.view_ = nullptr;
    detail::ChannelView& v = *view_;
    const std::uint32_t readers = v.header->active_reader_mask.load(std::memory_order_acquire);
    // Every reader's bit is set before the first push: a fast reader may release at once.
    v.slots[slot].holders.store(readers | detail::producer_bit, std::memory_order_release);
    std::uint32_t delivered = 0;
    for (std::uint32_t pending = readers; pending != 0; pending &= pending - 1) {
      const auto r = static_cast<std::uint32_t>(std::countr_zero(pending));
      if (v.ring(r).try_push(slot)) {
        ++delivered;
      } else {
        v.readers[r].ring_full_drops.fetch_add(1, std::memory_order_relaxed);
        v.header->counters.ring_full_drops.fetch_add(1, std::memory_order_relaxed);
        v.drop_holder(slot, 1u << r);
      }
    }
    v.header->counters.published.fetch_add(1, std::memory_order_relaxed);
    v.drop_holder(slot, detail::producer_bit);
    return delivered;
  }

  // Off the hot path (one kill(pid, 0) per reader), from the producer's thread only: takes back
  // every reference held by a reader that died (SIGKILL) or detached, and frees its reader id.
  // Returns the number of readers reclaimed.
  std::uint32_t reclaim_readers() noexcept;

  detail::LatestBlock& latest_state() const noexcept { return view_->latest(); }
  TelemetryRing& telemetry() const noexcept { return view_->telemetry(); }
  // The setpoint sink's CAN transmit stamps and counts (one writer: its service thread).
  CanTxRing& can_tx() const noexcept { return view_->can_tx(); }
  CanTxCounters& can_tx_counters() const noexcept { return view_->header->can_tx; }
  const SegmentCounters& counters() const noexcept { return view_->header->counters; }
  // The producer writes its camera's stream statistics here (one writer).
  CameraStreamCounters& camera_counters() const noexcept { return view_->header->camera; }
  const Region& region() const noexcept { return view_->region; }
  std::uint32_t free_slots() const noexcept { return view_->count_free(); }
  std::uint32_t active_readers() const noexcept {
    return static_cast<std::uint32_t>(std::popcount(view_->header->active_reader_mask.load()));
  }

 private:
  explicit Publisher(std::unique_ptr<detail::ChannelView> view) noexcept : view_(std::move(view)) {}
  std::unique_ptr<detail::ChannelView> view_;  // stable address for Loans across moves
};

}  // namespace dartcatch::shm

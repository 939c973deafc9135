#pragma once
// Reader side of a frame channel. take() hands out a Sample: a read-only view of the slot, in
// place in shared memory (zero copy); dropping the Sample releases this reader's reference.
// Samples must not outlive their Subscriber.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <unistd.h>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/shm/channel_view.hpp"
#include "dartcatch/shm/shm_error.hpp"

namespace dartcatch::shm {

class Sample {
 public:
  Sample(Sample&& other) noexcept : view_(other.view_), slot_(other.slot_), bit_(other.bit_) {
    other.view_ = nullptr;
  }
  Sample& operator=(Sample&& other) noexcept {
    if (this != &other) {
      (void)release();
      view_ = other.view_;
      slot_ = other.slot_;
      bit_ = other.bit_;
      other.view_ = nullptr;
    }
    return *this;
  }
  Sample(const Sample&) = delete;
  Sample& operator=(const Sample&) = delete;
  ~Sample() { (void)release(); }

  const FrameHeader& header() const noexcept { return view_->frames[slot_]; }
  std::span<const std::byte> payload() const noexcept { return {view_->payload(slot_), view_->max_frame_bytes}; }
  template <class T>
  const T* payload_as() const noexcept {
    static_assert(is_shm_payload_v<T>, "payloads are shared between processes: plain data only");
    if (sizeof(T) > view_->max_frame_bytes) return nullptr;
    return std::launder(reinterpret_cast<const T*>(view_->payload(slot_)));
  }
  std::uint32_t slot() const noexcept { return slot_; }
  // Offset of the payload in the segment: the same number in every process (zero copy).
  std::uint64_t payload_offset() const noexcept { return view_->region.offset_of(view_->payload(slot_)); }

  // Gives the reference back now (otherwise the destructor does). Idempotent.
  ShmResult<void> release() noexcept {
    if (view_ == nullptr) return {};
    detail::ChannelView* v = view_;
    view_ = nullptr;
    if (!v->drop_holder(slot_, bit_)) return std::unexpected(ShmError::double_release);
    return {};
  }

 private:
  friend class Subscriber;
  Sample(detail::ChannelView* view, std::uint32_t slot, std::uint32_t bit) noexcept
      : view_(view), slot_(slot), bit_(bit) {}
  detail::ChannelView* view_;
  std::uint32_t slot_;
  std::uint32_t bit_;
};

class Subscriber {
 public:
  // Attaches by name and registers as a reader (fails when all reader ids are taken).
  static Result<Subscriber> attach(const std::string& name, const SegmentConfig* expected = nullptr,
                                   const RegionOptions& options = {});
  Subscriber(Subscriber&&) noexcept = default;
  Subscriber& operator=(Subscriber&&) noexcept = default;
  ~Subscriber();  // releases what is still queued and leaves; the producer frees the id

  // Hot path. ring_empty when nothing is pending; segment_retired when the producer restarted
  // (attach again by name); not_attached when the producer reclaimed this reader.
  ShmResult<Sample> take() noexcept {
    detail::ChannelView& v = *view_;
    if (v.header->state.load(std::memory_order_acquire) != SegmentState::live)
      return std::unexpected(ShmError::segment_retired);
    detail::ReaderEntry& me = v.readers[reader_];
    if (me.state.load(std::memory_order_relaxed) != detail::ReaderState::active ||
        me.pid.load(std::memory_order_relaxed) != pid_)
      return std::unexpected(ShmError::not_attached);
    std::uint32_t slot = 0;
    if (!v.ring(reader_).try_pop(slot)) return std::unexpected(ShmError::ring_empty);
    me.received.fetch_add(1, std::memory_order_relaxed);
    return Sample(view_.get(), slot, 1u << reader_);
  }

  std::uint32_t reader_id() const noexcept { return reader_; }
  std::uint64_t creation_id() const noexcept { return view_->header->creation_id; }
  std::uint64_t ring_full_drops() const noexcept {
    return view_->readers[reader_].ring_full_drops.load(std::memory_order_relaxed);
  }
  const SegmentCounters& counters() const noexcept { return view_->header->counters; }
  const CameraStreamCounters& camera_counters() const noexcept { return view_->header->camera; }
  const detail::LatestBlock& latest_state() const noexcept { return view_->latest(); }
  const TelemetryRing& telemetry() const noexcept { return view_->telemetry(); }
  const Region& region() const noexcept { return view_->region; }

 private:
  Subscriber(std::unique_ptr<detail::ChannelView> view, std::uint32_t reader, std::int32_t pid) noexcept
      : view_(std::move(view)), reader_(reader), pid_(pid) {}
  std::unique_ptr<detail::ChannelView> view_;
  std::uint32_t reader_ = 0;
  std::int32_t pid_ = 0;
};

}  // namespace dartcatch::shm

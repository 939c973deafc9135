#pragma once
// A read-only look at a running producer's segment, for monitors and the latency profiler in
// another process. Unlike Subscriber it takes no reader id and receives no frames, so the
// producer publishes exactly as if it were not there; unlike Region::attach it maps the segment
// read-only (PROT_READ, from an O_RDONLY descriptor), does not lock or pre-fault it and maps only
// the part before the payloads: it cannot write the segment, and the kernel enforces that.
#include <cstdint>
#include <string>

#include "dartcatch/drivers/error.hpp"
#include "dartcatch/shm/can_tx_ring.hpp"
#include "dartcatch/shm/latest_state.hpp"
#include "dartcatch/shm/segment_layout.hpp"
#include "dartcatch/shm/seqlock.hpp"
#include "dartcatch/shm/telemetry_ring.hpp"

namespace dartcatch::shm {

// Why an observe() failed, so a caller can say "no appliance" apart from "other version".
enum class ObserveFailure : std::uint8_t { not_found, incompatible, not_live, system };

struct ObserveError {
  ObserveFailure kind = ObserveFailure::system;
  std::string message;  // names the segment and what differs
};

class Observer {
 public:
  static std::expected<Observer, ObserveError> observe(const std::string& name);

  Observer(Observer&& other) noexcept;
  Observer& operator=(Observer&& other) noexcept;
  Observer(const Observer&) = delete;
  Observer& operator=(const Observer&) = delete;
  ~Observer();

  const SegmentHeader& header() const noexcept { return *reinterpret_cast<const SegmentHeader*>(base_); }
  const SegmentCounters& counters() const noexcept { return header().counters; }
  const CameraStreamCounters& camera_counters() const noexcept { return header().camera; }
  const TelemetryRing& telemetry() const noexcept {
    return *reinterpret_cast<const TelemetryRing*>(base_ + header().layout.telemetry);
  }
  const CanTxRing& can_tx() const noexcept {
    return *reinterpret_cast<const CanTxRing*>(base_ + header().layout.can_tx);
  }
  const CanTxCounters& can_tx_counters() const noexcept { return header().can_tx; }
  const SeqlockBlock<LatestState>& latest_state() const noexcept {
    return *reinterpret_cast<const SeqlockBlock<LatestState>*>(base_ + header().layout.latest_state);
  }
  // Still the producer's current segment: live, and the producer process exists.
  bool producer_alive() const noexcept;
  std::int32_t producer_pid() const noexcept { return header().producer_pid; }
  std::uint64_t creation_id() const noexcept { return header().creation_id; }
  const std::string& name() const noexcept { return name_; }
  std::size_t mapped_bytes() const noexcept { return size_; }

 private:
  Observer() = default;
  const std::byte* base_ = nullptr;
  std::size_t size_ = 0;
  std::string name_;
};

}  // namespace dartcatch::shm

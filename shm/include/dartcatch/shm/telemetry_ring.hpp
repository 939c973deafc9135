#pragma once
// Overwrite-oldest ring of per-frame stage timestamps. The real-time writer never waits: it
// overwrites the oldest entry. A reader (the latency profiler, maybe in another process) keeps
// its own cursor; when the writer has lapped it, the reader skips to the oldest entry still
// present and counts what it lost. Each entry carries its own sequence (a per-entry seqlock).
#include <atomic>
#include <cstdint>
#include <cstring>
#include <new>
#include <optional>
#include <type_traits>

namespace dartcatch::shm {

enum class Stage : std::uint8_t {
  trigger, exposure, frame_complete, detection_done, tracker_done, setpoint_sent, count
};

// What else the profiler needs to know about a trigger (StageTimestamps::flags).
enum StageFlag : std::uint32_t {
  stage_flag_windowed = 1u << 0,    // every present camera read an ROI window, not the full frame
  stage_flag_setpoint = 1u << 1,    // a setpoint was handed to the sink (t_ns[setpoint_sent] is set)
  stage_flag_unusable = 1u << 2,    // a present frame was incomplete (not run through the detector)
};

// One processed trigger, written by the tracker (times: CLOCK_MONOTONIC ns, 0 = not reached).
struct StageTimestamps {
  std::uint64_t frame_sequence = 0;  // the trigger sequence
  std::uint64_t t_ns[static_cast<int>(Stage::count)] = {};
  std::uint32_t cameras_present = 0;  // bit c: camera c's frame took part
  std::uint32_t flags = 0;            // StageFlag bits
};
static_assert(std::is_trivially_copyable_v<StageTimestamps>);

class TelemetryRing {
  static constexpr std::size_t words = sizeof(StageTimestamps) / 8;
  static_assert(sizeof(StageTimestamps) % 8 == 0);

  struct Entry {
    std::atomic<std::uint64_t> sequence{0};  // 2*(index+1) when stable, odd while written
    std::atomic<std::uint64_t> data[words];
  };

 public:
  static constexpr std::size_t bytes_for(std::uint32_t capacity) noexcept {
    return sizeof(TelemetryRing) + sizeof(Entry) * capacity;
  }
  static TelemetryRing* construct_at(void* memory, std::uint32_t capacity) noexcept {
    auto* ring = ::new (memory) TelemetryRing(capacity);
    for (std::uint32_t i = 0; i < capacity; ++i) ::new (&ring->entries()[i]) Entry();
    return ring;
  }

  // Writer (one). Wait-free.
  void write(const StageTimestamps& value) noexcept {
    const std::uint64_t index = next_.load(std::memory_order_relaxed);
    Entry& e = entries()[index % capacity_];
    std::uint64_t w[words];
    std::memcpy(w, &value, sizeof(value));
    e.sequence.store(2 * index + 1, std::memory_order_relaxed);
    for (std::size_t i = 0; i < words; ++i) e.data[i].store(w[i], std::memory_order_release);
    e.sequence.store(2 * (index + 1), std::memory_order_release);
    next_.store(index + 1, std::memory_order_release);
  }

  std::uint64_t written() const noexcept { return next_.load(std::memory_order_acquire); }
  std::uint32_t capacity() const noexcept { return capacity_; }

  // A reader's private position; lives in the reader's own memory.
  struct Cursor {
    std::uint64_t next = 0;
    std::uint64_t lost = 0;  // entries overwritten before this reader got to them
  };

  // Next entry for this cursor, or empty when the reader is caught up.
  std::optional<StageTimestamps> read(Cursor& cursor) const noexcept {
    for (;;) {
      const std::uint64_t head = next_.load(std::memory_order_acquire);
      if (cursor.next >= head) return std::nullopt;
      if (head - cursor.next > capacity_) {  // lapped: jump to the oldest entry still present
        cursor.lost += head - capacity_ - cursor.next;
        cursor.next = head - capacity_;
      }
      const Entry& e = entries()[cursor.next % capacity_];
      const std::uint64_t want = 2 * (cursor.next + 1);
      const std::uint64_t before = e.sequence.load(std::memory_order_acquire);
      std::uint64_t w[words];
      for (std::size_t i = 0; i < words; ++i) w[i] = e.data[i].load(std::memory_order_acquire);
      const std::uint64_t after = e.sequence.load(std::memory_order_relaxed);
      if (before == want && after == want) {
        ++cursor.next;
        StageTimestamps out;
        std::memcpy(static_cast<void*>(&out), w, sizeof(out));
        return out;
      }
      if (before > want || after > want) {  // overwritten meanwhile: count it and move on
        ++cursor.lost;
        ++cursor.next;
      }
      // else: being written right now for this index; loop and re-check.
    }
  }

 private:
  explicit TelemetryRing(std::uint32_t capacity) noexcept : capacity_(capacity) {}
  Entry* entries() noexcept { return reinterpret_cast<Entry*>(this + 1); }
  const Entry* entries() const noexcept { return reinterpret_cast<const Entry*>(this + 1); }

  alignas(64) std::atomic<std::uint64_t> next_{0};
  alignas(64) std::uint32_t capacity_;
};

}  // namespace dartcatch::shm

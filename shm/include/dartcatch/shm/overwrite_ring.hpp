#pragma once
// Overwrite-oldest ring of plain records, one writer, any number of readers in any process. The
// writer never waits: it overwrites the oldest entry. A reader keeps its own cursor; when the
// writer has lapped it, the reader skips to the oldest entry still present and counts what it
// lost. Each entry carries its own sequence (a per-entry seqlock). Used for the tracker's
// StageTimestamps (TelemetryRing, telemetry_ring.hpp) and the setpoint sink's CAN transmit
// stamps (CanTxRing, can_tx_ring.hpp): each ring has exactly one writer thread.
#include <atomic>
#include <cstdint>
#include <cstring>
#include <new>
#include <optional>
#include <type_traits>

namespace dartcatch::shm {

template <class Record>
class OverwriteRing {
  static_assert(std::is_trivially_copyable_v<Record>, "records are shared between processes: plain data only");
  static constexpr std::size_t words = sizeof(Record) / 8;
  static_assert(sizeof(Record) % 8 == 0);

  struct Entry {
    std::atomic<std::uint64_t> sequence{0};  // 2*(index+1) when stable, odd while written
    std::atomic<std::uint64_t> data[words];
  };

 public:
  static constexpr std::size_t bytes_for(std::uint32_t capacity) noexcept {
    return sizeof(OverwriteRing) + sizeof(Entry) * capacity;
  }
  static OverwriteRing* construct_at(void* memory, std::uint32_t capacity) noexcept {
    auto* ring = ::new (memory) OverwriteRing(capacity);
    for (std::uint32_t i = 0; i < capacity; ++i) ::new (&ring->entries()[i]) Entry();
    return ring;
  }

  // Writer (one). Wait-free.
  void write(const Record& value) noexcept {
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
  std::optional<Record> read(Cursor& cursor) const noexcept {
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
        Record out;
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
  explicit OverwriteRing(std::uint32_t capacity) noexcept : capacity_(capacity) {}
  Entry* entries() noexcept { return reinterpret_cast<Entry*>(this + 1); }
  const Entry* entries() const noexcept { return reinterpret_cast<const Entry*>(this + 1); }

  alignas(64) std::atomic<std::uint64_t> next_{0};
  alignas(64) std::uint32_t capacity_;
};

}  // namespace dartcatch::shm

#pragma once
// Single-producer single-consumer bounded ring of trivially copyable values, constructed in
// caller-provided memory (a shared-memory segment, or the heap for threads). Lock-free, no
// allocation, no syscalls. Each side keeps a cached copy of the other's index so that the shared
// cache line is only read when the cached value says the ring looks full/empty.
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>

namespace dartcatch::shm {

inline constexpr std::size_t cache_line = 64;

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "ring items are copied between processes");
  static_assert(!std::is_pointer_v<T>, "pointers are meaningless in another process");
  static_assert(std::atomic<std::uint64_t>::is_always_lock_free, "cross-process atomics");

 public:
  // capacity must be a power of two.
  static constexpr std::size_t bytes_for(std::uint32_t capacity) noexcept {
    return sizeof(SpscRing) + sizeof(T) * capacity;
  }
  static SpscRing* construct_at(void* memory, std::uint32_t capacity) noexcept {
    return ::new (memory) SpscRing(capacity);
  }
  static constexpr bool valid_capacity(std::uint32_t c) noexcept { return c != 0 && (c & (c - 1)) == 0; }

  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // Producer side. False when full (the caller counts the drop; it never waits).
  bool try_push(const T& value) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - producer_cached_head_ >= capacity_) {
      producer_cached_head_ = head_.load(std::memory_order_acquire);
      if (tail - producer_cached_head_ >= capacity_) return false;
    }
    items()[tail & mask_] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer side. False when empty.
  bool try_pop(T& out) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == consumer_cached_tail_) {
      consumer_cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head == consumer_cached_tail_) return false;
    }
    out = items()[head & mask_];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // Approximate from any thread; exact from either side when the other is idle.
  std::uint64_t size() const noexcept {
    return tail_.load(std::memory_order_acquire) - head_.load(std::memory_order_acquire);
  }
  std::uint32_t capacity() const noexcept { return capacity_; }

  // Only when neither side is running (e.g. the consumer process died): discards the contents.
  void reset_consumer_to_producer() noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    head_.store(tail, std::memory_order_release);
    consumer_cached_tail_ = tail;
  }

  // Every item still queued (consumer side, while the consumer is not running).
  template <class F>
  void for_each_queued(F&& f) const noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_acquire);
    for (std::uint64_t i = head_.load(std::memory_order_acquire); i != tail; ++i) f(items()[i & mask_]);
  }

 private:
  explicit SpscRing(std::uint32_t capacity) noexcept : capacity_(capacity), mask_(capacity - 1) {}

  T* items() noexcept { return reinterpret_cast<T*>(this + 1); }
  const T* items() const noexcept { return reinterpret_cast<const T*>(this + 1); }

  alignas(cache_line) std::atomic<std::uint64_t> head_{0};  // written by the consumer
  std::uint64_t consumer_cached_tail_ = 0;
  alignas(cache_line) std::atomic<std::uint64_t> tail_{0};  // written by the producer
  std::uint64_t producer_cached_head_ = 0;
  alignas(cache_line) std::uint32_t capacity_;
  std::uint32_t mask_;
};

}  // namespace dartcatch::shm

#pragma once
// A bounded single-producer single-consumer queue for hand-overs between two driver threads
// (capture thread -> sensor thread buffers, sensor thread -> capture thread frames). drivers/
// may not use shm/'s ring (layering), and this one needs no shared memory: storage is allocated
// once at construction, push and pop are wait-free and allocation-free.
#include <algorithm>
#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace dartcatch::detail {

template <typename T>
class SpscQueue {
 public:
  explicit SpscQueue(std::size_t min_capacity)
      : slots_(std::bit_ceil(std::max<std::size_t>(min_capacity, 1))), mask_(slots_.size() - 1),
        capacity_(std::max<std::size_t>(min_capacity, 1)) {}

  std::size_t capacity() const { return capacity_; }

  // Producer only.
  bool push(const T& value) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_.load(std::memory_order_acquire) >= capacity_) return false;
    slots_[tail & mask_] = value;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }
  // Producer only: how many more push() calls are sure to succeed.
  std::size_t free_slots() const {
    const std::uint64_t used = tail_.load(std::memory_order_relaxed) - head_.load(std::memory_order_acquire);
    return capacity_ - static_cast<std::size_t>(used);
  }

  // Consumer only.
  std::optional<T> pop() {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return std::nullopt;
    T value = slots_[head & mask_];
    head_.store(head + 1, std::memory_order_release);
    return value;
  }
  // Consumer only.
  const T* front() const {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[head & mask_];
  }

 private:
  static constexpr std::size_t kLine = 64;  // keeps the two indices off each other's cache line
  std::vector<T> slots_;
  std::size_t mask_;
  std::size_t capacity_;
  alignas(kLine) std::atomic<std::uint64_t> head_{0};
  alignas(kLine) std::atomic<std::uint64_t> tail_{0};
};

}  // namespace dartcatch::detail

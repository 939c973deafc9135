#pragma once
// Latest-state block: one writer publishes a trivially copyable record; any number of readers in
// any process copy it out consistently without ever making the writer wait. The record is kept
// as relaxed atomic words so a reader racing the writer reads torn-but-defined data, which the
// sequence check then discards (a plain memcpy would be a data race). Release stores and
// acquire loads per word order the words against the sequence without fences, which
// ThreadSanitizer cannot model (and which cost the same on x86).
#include <array>
#include <atomic>
#include <bit>
#include <cstdint>
#include <cstring>
#include <optional>
#include <type_traits>

namespace dartcatch::shm {

template <class T>
class SeqlockBlock {
  static_assert(std::is_trivially_copyable_v<T>, "the record is copied across processes");
  static constexpr std::size_t word_count = (sizeof(T) + 7) / 8;

 public:
  // Writer side (one writer). Wait-free.
  void write(const T& value) noexcept {
    std::array<std::uint64_t, word_count> words{};
    std::memcpy(words.data(), &value, sizeof(T));
    const std::uint64_t seq = sequence_.load(std::memory_order_relaxed);
    sequence_.store(seq + 1, std::memory_order_relaxed);  // odd: write in progress
    for (std::size_t i = 0; i < word_count; ++i) words_[i].store(words[i], std::memory_order_release);
    sequence_.store(seq + 2, std::memory_order_release);
  }

  // Reader side: one attempt; empty when a write overlapped (retry) or nothing was written yet.
  std::optional<T> try_read() const noexcept {
    const std::uint64_t before = sequence_.load(std::memory_order_acquire);
    if (before == 0 || (before & 1) != 0) return std::nullopt;
    std::array<std::uint64_t, word_count> words{};
    for (std::size_t i = 0; i < word_count; ++i) words[i] = words_[i].load(std::memory_order_acquire);
    if (sequence_.load(std::memory_order_relaxed) != before) return std::nullopt;
    T out;
    std::memcpy(static_cast<void*>(&out), words.data(), sizeof(T));
    return out;
  }

  // Retries a bounded number of times (the writer holds the odd state for nanoseconds).
  std::optional<T> read(int attempts = 1000) const noexcept {
    for (int i = 0; i < attempts; ++i)
      if (auto v = try_read()) return v;
    return std::nullopt;
  }

  std::uint64_t version() const noexcept { return sequence_.load(std::memory_order_acquire) / 2; }

 private:
  alignas(64) std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, word_count> words_{};
};

}  // namespace dartcatch::shm

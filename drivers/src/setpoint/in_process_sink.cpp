// InProcessSink: a single-writer, single-reader latest-value mailbox. The setpoint is stored as
// atomic 64-bit words under a seqlock, so neither side ever waits for the other and there is
// no data race for the sanitizers to find (every shared byte is an atomic). On x86 the
// acquire/release word accesses cost nothing over relaxed ones.
#include <array>
#include <bit>
#include <type_traits>

#include "dartcatch/drivers/setpoint/setpoint_sink.hpp"

namespace dartcatch::setpoint {

namespace {
constexpr std::size_t kWords = sizeof(Setpoint) / 8;
using Words = std::array<std::uint64_t, kWords>;
static_assert(std::is_trivially_copyable_v<Setpoint>);
}  // namespace

void InProcessSink::offer(const Setpoint& setpoint) noexcept {
  // Single writer: only this thread changes version_, so a relaxed read of it is exact.
  const std::uint64_t version = version_.load(std::memory_order_relaxed);
  // Claim the previous setpoint before overwriting it; if the reader claimed it first it was
  // taken, otherwise it is replaced and the reader can no longer get it.
  if (unclaimed_version_.exchange(0, std::memory_order_acq_rel) != 0) {
    replaced_.fetch_add(1, std::memory_order_relaxed);
  }
  version_.store(version + 1, std::memory_order_relaxed);
  // Release on each word (not a fence: ThreadSanitizer cannot model fences): a reader that
  // sees a new word also sees the odd version on its second version read.
  const auto words = std::bit_cast<Words>(setpoint);
  for (std::size_t i = 0; i < kWords; ++i) words_[i].store(words[i], std::memory_order_release);
  version_.store(version + 2, std::memory_order_release);
  unclaimed_version_.store(version + 2, std::memory_order_release);
  offered_.fetch_add(1, std::memory_order_relaxed);
}

SinkCounters InProcessSink::counters() const noexcept {
  SinkCounters counters;
  counters.offered = offered_.load(std::memory_order_relaxed);
  counters.replaced = replaced_.load(std::memory_order_relaxed);
  counters.failed = 0;  // an in-process mailbox cannot refuse a setpoint
  return counters;
}

std::optional<Setpoint> InProcessSink::take() noexcept {
  for (;;) {
    std::uint64_t unclaimed = unclaimed_version_.load(std::memory_order_acquire);
    if (unclaimed == 0) return std::nullopt;
    const std::uint64_t before = version_.load(std::memory_order_acquire);
    // A different version means the writer is overwriting (odd) or has already overwritten
    // (and so claimed) this one: look again.
    if (before != unclaimed) continue;
    Words words;
    // Acquire on each word keeps the second version read after all of them.
    for (std::size_t i = 0; i < kWords; ++i) words[i] = words_[i].load(std::memory_order_acquire);
    if (version_.load(std::memory_order_relaxed) != before) continue;  // torn: retry
    // The copy is consistent; it is ours only if the writer has not claimed it meanwhile.
    if (unclaimed_version_.compare_exchange_strong(unclaimed, 0, std::memory_order_acq_rel)) {
      return std::bit_cast<Setpoint>(words);
    }
  }
}

}  // namespace dartcatch::setpoint

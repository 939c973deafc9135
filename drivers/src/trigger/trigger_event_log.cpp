#include "dartcatch/drivers/trigger/trigger_event_log.hpp"

#include <algorithm>
#include <bit>

namespace dartcatch::trigger {

TriggerEventLog::TriggerEventLog(std::size_t capacity, std::int64_t nominal_period_ns)
    : entries_(std::make_unique<Entry[]>(std::bit_ceil(std::max<std::size_t>(capacity, 2)))),
      mask_(std::bit_ceil(std::max<std::size_t>(capacity, 2)) - 1),
      nominal_period_ns_(std::max<std::int64_t>(nominal_period_ns, 1)) {}

bool TriggerEventLog::record(const TriggerEvent& e) noexcept {
  const std::int64_t last = last_sequence_.load(std::memory_order_relaxed);
  if (e.sequence < 0 || e.sequence <= last || (last >= 0 && e.host_ns <= last_ns_.load(std::memory_order_relaxed))) {
    refused_.fetch_add(1, std::memory_order_relaxed);
    return false;
  }
  Entry& slot = entries_[static_cast<std::size_t>(e.sequence) & mask_];
  const std::uint32_t v = slot.version.load(std::memory_order_relaxed);
  slot.version.store(v + 1, std::memory_order_relaxed);
  std::atomic_thread_fence(std::memory_order_release);
  slot.sequence.store(e.sequence, std::memory_order_relaxed);
  slot.host_ns.store(e.host_ns, std::memory_order_relaxed);
  slot.uncertainty_ns.store(e.uncertainty_ns, std::memory_order_relaxed);
  slot.device_ns.store(e.device_ns, std::memory_order_relaxed);
  slot.source.store(static_cast<std::uint8_t>(e.source), std::memory_order_relaxed);
  slot.quality.store(static_cast<std::uint8_t>(e.quality), std::memory_order_relaxed);
  slot.version.store(v + 2, std::memory_order_release);
  if (first_sequence_.load(std::memory_order_relaxed) < 0) {
    first_ns_.store(e.host_ns, std::memory_order_relaxed);
    first_sequence_.store(e.sequence, std::memory_order_release);
  }
  last_ns_.store(e.host_ns, std::memory_order_relaxed);
  last_sequence_.store(e.sequence, std::memory_order_release);
  recorded_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

bool TriggerEventLog::read(std::int64_t sequence, TriggerEvent& out) const noexcept {
  if (sequence < 0) return false;
  const Entry& slot = entries_[static_cast<std::size_t>(sequence) & mask_];
  for (int attempt = 0; attempt < 4; ++attempt) {
    const std::uint32_t before = slot.version.load(std::memory_order_acquire);
    if (before & 1u) continue;
    out.sequence = slot.sequence.load(std::memory_order_relaxed);
    out.host_ns = slot.host_ns.load(std::memory_order_relaxed);
    out.uncertainty_ns = slot.uncertainty_ns.load(std::memory_order_relaxed);
    out.device_ns = slot.device_ns.load(std::memory_order_relaxed);
    out.source = static_cast<TriggerSourceKind>(slot.source.load(std::memory_order_relaxed));
    out.quality = static_cast<TimestampQuality>(slot.quality.load(std::memory_order_relaxed));
    std::atomic_thread_fence(std::memory_order_acquire);
    if (slot.version.load(std::memory_order_relaxed) == before) return out.sequence == sequence;
  }
  return false;  // being overwritten right now: as good as gone
}

std::optional<TriggerEvent> TriggerEventLog::find(std::int64_t sequence) const noexcept {
  TriggerEvent e;
  if (!read(sequence, e)) return std::nullopt;
  return e;
}

std::int64_t TriggerEventLog::period_ns() const {
  const std::int64_t first = first_sequence_.load(std::memory_order_acquire);
  const std::int64_t last = last_sequence_.load(std::memory_order_acquire);
  if (first < 0 || last <= first) return nominal_period_ns_;
  return std::max<std::int64_t>((last_ns_.load(std::memory_order_relaxed) - first_ns_.load(std::memory_order_relaxed)) / (last - first), 1);
}

std::int64_t TriggerEventLog::trigger_ns(std::int64_t sequence) const {
  TriggerEvent e;
  if (read(sequence, e)) return e.host_ns;
  const std::int64_t period = period_ns();
  const std::int64_t last = last_sequence_.load(std::memory_order_acquire);
  if (last < 0) return sequence * period;  // nothing seen yet: any increasing guess
  if (sequence > last) return last_ns_.load(std::memory_order_relaxed) + (sequence - last) * period;
  // A pulse the source lost, or older than the log holds: between the nearest held events
  // (interpolated, so the timeline stays increasing), else extrapolated from the one held.
  constexpr std::int64_t kSearch = 64;
  const std::int64_t oldest_held = std::max<std::int64_t>(last - static_cast<std::int64_t>(mask_), 0);
  TriggerEvent below, above;
  bool has_below = false, has_above = false;
  for (std::int64_t s = sequence - 1; s >= std::max(sequence - kSearch, oldest_held) && !has_below; --s) has_below = read(s, below);
  for (std::int64_t s = sequence + 1; s <= std::min(sequence + kSearch, last) && !has_above; ++s) has_above = read(s, above);
  if (has_below && has_above) {
    return below.host_ns + (above.host_ns - below.host_ns) * (sequence - below.sequence) / (above.sequence - below.sequence);
  }
  if (has_above) return above.host_ns - (above.sequence - sequence) * period;
  if (has_below) return below.host_ns + (sequence - below.sequence) * period;
  return last_ns_.load(std::memory_order_relaxed) - (last - sequence) * period;
}

}  // namespace dartcatch::trigger

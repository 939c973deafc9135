#include "dartcatch/rt/pipeline/trigger_accounting.hpp"

#include <algorithm>
#include <cstdlib>

namespace dartcatch::rt {

std::optional<trigger::TriggerEvent> TriggerAccounting::released(std::int64_t sequence, std::int64_t frame_trigger_ns) noexcept {
  if (log_ == nullptr) return std::nullopt;
  // Events between the previous released trigger and this one had no frames. Only the log's
  // window can be checked: older ones are gone, and a run begins with none released.
  if (last_released_ >= 0 && sequence > last_released_ + 1) {
    constexpr std::int64_t kMaxScan = 4096;
    const std::int64_t from = std::max(last_released_ + 1, sequence - kMaxScan);
    const std::int64_t logged = log_->last_sequence();
    for (std::int64_t s = from; s < sequence; ++s) {
      if (s > logged && unsettled_count_ < kMaxUnsettled) {
        unsettled_[unsettled_count_++] = Unsettled{s, kNoFrames};  // judged once logged
      } else {
        counters_.events_without_frames += log_->find(s).has_value() ? 1 : 0;
      }
    }
  }
  last_released_ = std::max(last_released_, sequence);
  settle();
  const auto event = log_->find(sequence);
  if (event) {
    judge(*event, frame_trigger_ns);
    return event;
  }
  if (sequence > log_->last_sequence() && unsettled_count_ < kMaxUnsettled) {
    unsettled_[unsettled_count_++] = Unsettled{sequence, frame_trigger_ns};  // not drained yet
  } else {
    ++counters_.triggers_without_event;
  }
  return std::nullopt;
}

void TriggerAccounting::judge(const trigger::TriggerEvent& event, std::int64_t frame_trigger_ns) noexcept {
  ++counters_.events_matched;
  const std::int64_t tolerance = tolerance_ns_ > 0 ? tolerance_ns_ : log_->period_ns() / 4;
  if (std::llabs(event.host_ns - frame_trigger_ns) > tolerance) ++counters_.time_mismatches;
}

void TriggerAccounting::settle() noexcept {
  if (log_ == nullptr || unsettled_count_ == 0) return;
  const std::int64_t logged = log_->last_sequence();
  std::size_t kept = 0;
  for (std::size_t i = 0; i < unsettled_count_; ++i) {
    const Unsettled u = unsettled_[i];
    if (u.sequence > logged) {
      unsettled_[kept++] = u;
      continue;
    }
    if (u.frame_trigger_ns == kNoFrames) {
      counters_.events_without_frames += log_->find(u.sequence).has_value() ? 1 : 0;
    } else if (const auto event = log_->find(u.sequence)) {
      judge(*event, u.frame_trigger_ns);
      ++counters_.events_matched_late;
    } else {
      ++counters_.triggers_without_event;
    }
  }
  unsettled_count_ = kept;
}

}  // namespace dartcatch::rt

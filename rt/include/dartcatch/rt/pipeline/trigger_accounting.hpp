#pragma once
// Frames against the trigger source's events (docs/trigger.md, "Pairing frames with trigger
// events"): the tracker releases triggers in sequence order; each one is looked up in the
// trigger log. A released trigger with no event is counted (frames without a trigger event:
// processed on the camera's own timing); an event whose sequence no frame claimed before a
// later trigger was released is counted (an event without frames); an event whose time differs
// from the frames' by more than the tolerance is counted (mismatched: the camera's trigger
// mapping and the source disagree). A matched event's time is the trigger time of the
// measurement. An event the log does not have *yet* (the source's reader has not drained it)
// is judged later, when the log has moved past it: matched late (the measurement used the
// camera's time) or missing. No allocation; the tracker thread only.
#include <climits>
#include <cstdint>
#include <optional>

#include "dartcatch/drivers/trigger/trigger_event_log.hpp"

namespace dartcatch::rt {

struct TriggerAccountingCounters {
  std::uint64_t events_matched = 0;          // including those matched late
  std::uint64_t events_matched_late = 0;     // logged only after their frames were processed
  std::uint64_t triggers_without_event = 0;  // released triggers the log never had
  std::uint64_t events_without_frames = 0;   // logged events no camera's frame came for
  std::uint64_t time_mismatches = 0;         // matched, but |event - frame trigger time| > tolerance
};

class TriggerAccounting {
 public:
  // `log` may be null (no trigger source): then nothing is counted and no event is returned.
  // `tolerance_ns` <= 0: a quarter of the log's period.
  explicit TriggerAccounting(const trigger::TriggerEventLog* log, std::int64_t tolerance_ns = 0) noexcept
      : log_(log), tolerance_ns_(tolerance_ns) {}

  // Trigger `sequence`, whose frames say it fired at `frame_trigger_ns`, was released: its
  // event when the log has it (also when mismatched: it is the better clock).
  std::optional<trigger::TriggerEvent> released(std::int64_t sequence, std::int64_t frame_trigger_ns) noexcept;
  // Judges the triggers that were waiting for their event, where the log has moved past them.
  void settle() noexcept;

  const TriggerAccountingCounters& counters() const noexcept { return counters_; }
  std::size_t unsettled() const noexcept { return unsettled_count_; }  // waiting for the log

 private:
  const trigger::TriggerEventLog* log_;
  std::int64_t tolerance_ns_;
  void judge(const trigger::TriggerEvent& event, std::int64_t frame_trigger_ns) noexcept;

  struct Unsettled {
    std::int64_t sequence, frame_trigger_ns;
  };
  static constexpr std::size_t kMaxUnsettled = 64;
  static constexpr std::int64_t kNoFrames = INT64_MIN;  // an unsettled pulse no frame came for
  std::int64_t last_released_ = -1;
  Unsettled unsettled_[kMaxUnsettled]{};
  std::size_t unsettled_count_ = 0;
  TriggerAccountingCounters counters_;
};

}  // namespace dartcatch::rt

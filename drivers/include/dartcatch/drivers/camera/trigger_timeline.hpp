#pragma once
// When the cell's trigger line fired, in host CLOCK_MONOTONIC: what a camera driver needs to
// give each frame the trigger sequence and trigger time the pipeline pairs by. The simulated
// cell's TriggerClock is one; a hardware trigger generator (GPIO/USB, issue 8) will be another.
#include <cstdint>

namespace dartcatch::camera {

class TriggerTimeline {
 public:
  virtual ~TriggerTimeline() = default;
  // Host time of trigger `sequence` (>= 0).
  virtual std::int64_t trigger_ns(std::int64_t sequence) const = 0;
  // Nominal time between triggers.
  virtual std::int64_t period_ns() const = 0;

  // The last trigger at or before host time `host_ns` (-1 before the first). Triggers are
  // strictly increasing, so the nominal guess is corrected by at most a step or two.
  std::int64_t sequence_at_or_before(std::int64_t host_ns) const {
    const std::int64_t period = period_ns() > 0 ? period_ns() : 1;
    const std::int64_t first = trigger_ns(0);
    if (host_ns < first) return -1;
    std::int64_t seq = (host_ns - first) / period;
    while (seq > 0 && trigger_ns(seq) > host_ns) --seq;
    while (trigger_ns(seq + 1) <= host_ns) ++seq;
    return seq;
  }
};

}  // namespace dartcatch::camera

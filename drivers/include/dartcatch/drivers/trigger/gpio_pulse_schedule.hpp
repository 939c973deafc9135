#pragma once
// When the GPIO trigger's pulse thread makes each pulse. Slot k rises at
//   origin + offset + round(k * period)
// computed from k each time, so waking late never shifts the pulses after it (no drift).
// Rules for a thread that got to a slot late (docs/trigger.md, GPIO):
//  - a slot whose rise is a whole period or more behind when the thread gets to it is skipped
//    (it would run into the next one): a gap in the sequence, counted as such;
//  - a pulse whose rise was made more than half a period after its time is still made, and
//    counted late;
//  - a rise never comes sooner than half the nominal low time after the previous fall, so the
//    cameras see two pulses, not one long one.
// Pure arithmetic: no clock is read here, the caller passes the times.
#include <cstdint>

namespace dartcatch::trigger {

class GpioPulseSchedule {
 public:
  // rate_hz > 0 and 0 < width < period (validate() checked them); offset_ns >= 0.
  GpioPulseSchedule(double rate_hz, std::int64_t width_ns, std::int64_t offset_ns, std::int64_t origin_ns);

  std::int64_t rise_ns(std::uint64_t slot) const;
  std::int64_t width_ns() const { return width_ns_; }
  std::int64_t half_period_ns() const { return half_period_ns_; }
  std::int64_t period_ns() const { return period_ns_; }

  struct Next {
    std::uint64_t slot;     // the slot to make
    std::uint64_t skipped;  // slots from `first` on that were given up (sequence gap)
    std::int64_t wake_ns;   // when to raise the line
  };
  // The next pulse at or after slot `first`, for a thread that is at `now_ns` and lowered the
  // line at `last_fall_ns` (a time long before the origin for the first pulse).
  Next next(std::uint64_t first, std::int64_t now_ns, std::int64_t last_fall_ns) const;

  // Late: made more than half a period after the slot's time.
  bool late(std::uint64_t slot, std::int64_t made_ns) const { return made_ns - rise_ns(slot) > half_period_ns_; }

 private:
  double period_exact_ns_;
  std::int64_t period_ns_;
  std::int64_t half_period_ns_;
  std::int64_t width_ns_;
  std::int64_t min_low_ns_;
  std::int64_t first_rise_ns_;
};

}  // namespace dartcatch::trigger

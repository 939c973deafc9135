#pragma once
// The recent trigger events of a trigger source, as the camera drivers' TriggerTimeline: a
// camera's frame gets the sequence and host time of the real pulse that exposed it, not of a
// nominal clock. One writer (whoever drains the source, TriggerPump), any number of readers on
// other threads (camera delivery threads, the tracker); fixed capacity, no allocation after
// construction, no lock: each entry is a seqlock.
//
// Sequences the log does not hold (not yet arrived, or overwritten) are extrapolated from the
// nearest held event by the period measured over the held ones, so trigger_ns() stays strictly
// increasing as TriggerTimeline requires; find() says whether a sequence was really seen.
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>

#include "dartcatch/drivers/camera/trigger_timeline.hpp"
#include "dartcatch/drivers/trigger/trigger_source.hpp"

namespace dartcatch::trigger {

class TriggerEventLog final : public camera::TriggerTimeline {
 public:
  // `capacity` (rounded up to a power of two) recent events; `nominal_period_ns` is used until
  // two events have been seen.
  TriggerEventLog(std::size_t capacity, std::int64_t nominal_period_ns);

  // Writer only. Events must come in increasing sequence (the source's order); an event whose
  // sequence is not above the last one is refused (false) and counted.
  bool record(const TriggerEvent& event) noexcept;

  // Any thread.
  std::optional<TriggerEvent> find(std::int64_t sequence) const noexcept;
  std::int64_t trigger_ns(std::int64_t sequence) const override;
  std::int64_t period_ns() const override;
  std::int64_t last_sequence() const noexcept { return last_sequence_.load(std::memory_order_acquire); }
  std::uint64_t recorded() const noexcept { return recorded_.load(std::memory_order_relaxed); }
  std::uint64_t refused() const noexcept { return refused_.load(std::memory_order_relaxed); }

 private:
  struct Entry {
    std::atomic<std::uint32_t> version{0};  // odd while being written
    std::atomic<std::int64_t> sequence{-1};
    std::atomic<std::int64_t> host_ns{0};
    std::atomic<std::int64_t> uncertainty_ns{0};
    std::atomic<std::int64_t> device_ns{-1};
    std::atomic<std::uint8_t> source{0};
    std::atomic<std::uint8_t> quality{0};
  };
  bool read(std::int64_t sequence, TriggerEvent& out) const noexcept;

  std::unique_ptr<Entry[]> entries_;
  std::size_t mask_;
  std::int64_t nominal_period_ns_;
  std::atomic<std::int64_t> first_sequence_{-1}, first_ns_{0};
  std::atomic<std::int64_t> last_sequence_{-1}, last_ns_{0};
  std::atomic<std::uint64_t> recorded_{0}, refused_{0};
};

}  // namespace dartcatch::trigger
